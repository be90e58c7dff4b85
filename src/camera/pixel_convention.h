// The ONE place that defines how pixel indices map to continuous image coordinates.
//
// * RPC pixel coordinates (camera/rpc_model.h): integer values are pixel CENTRES; column 0 is
//   the centre of the first column, the image spans [-0.5, W - 0.5].
// * GDAL pixel/line coordinates (e.g. GDAL's RPC transformer, geotransforms): integer values are
//   pixel CORNERS, so gdal = rpc + 0.5 (measured on JAX_068: GDAL's RPC transformer returns
//   exactly our RPC column/row + 0.5).
// * Normalised coordinates of the affine cameras (METHOD §1.3): u = 2(col + 0.5)/W - 1, so the
//   pixel EDGES of the image are at u = -1 and u = +1 and the centre of pixel i is at
//   (2i + 1)/W - 1. The same holds for rows with H. The rasteriser and every resampling step use
//   these functions; there is no second convention (the reference's linspace(-1, 1, W) is not
//   used).
#pragma once

namespace eogs::camera {

// Offset from RPC pixel coordinates (centres at integers) to GDAL pixel/line (corners at
// integers): gdal = rpc + kGdalFromRpcOffset.
inline constexpr double kGdalFromRpcOffset = 0.5;

inline double GdalFromRpcPixel(double rpc_pixel) { return rpc_pixel + kGdalFromRpcOffset; }
inline double RpcFromGdalPixel(double gdal_pixel) { return gdal_pixel - kGdalFromRpcOffset; }

// RPC pixel coordinate (centre convention, may be fractional) -> normalised coordinate in
// [-1, 1] over an axis of `size` pixels (size > 0).
inline double NormalizedFromPixel(double pixel, int size) {
  return 2.0 * (pixel + 0.5) / size - 1.0;
}

// Inverse of NormalizedFromPixel.
inline double PixelFromNormalized(double normalized, int size) {
  return 0.5 * (normalized + 1.0) * size - 0.5;
}

// Normalised coordinate of the centre of pixel `index`: (2 index + 1)/size - 1.
inline double NormalizedPixelCenter(int index, int size) {
  return (2.0 * index + 1.0) / size - 1.0;
}

// Pixels per normalised unit along an axis of `size` pixels (d pixel / d normalised).
inline double PixelsPerNormalizedUnit(int size) { return 0.5 * size; }

}  // namespace eogs::camera

// Test-only access to the 19 JAX_068 views: the raw RPC from each GeoTIFF's RPC tags read by GDAL
// itself (GDALGetMetadata "RPC" + GDALExtractRPCInfoV2, the oracle the camera is checked
// against), the raster size, and the sun angles from the per-view JSON (rpc_raw/*.json).
#pragma once

#include "camera/rpc_model.h"
#include "camera/scene_frame.h"

#include <gdal.h>

#include <string>
#include <vector>

namespace eogs::camera::test {

struct JaxView {
  std::string name;  // e.g. "JAX_068_001_RGB"
  GDALRPCInfoV2 gdal_rpc{};
  RpcCoefficients rpc;
  int width = 0;
  int height = 0;
  double sun_azimuth_deg = 0.0;
  double sun_elevation_deg = 0.0;
};

// All views under Jax068Dir()/images, sorted by name; empty when the data is absent.
const std::vector<JaxView>& JaxViews();

// RpcView list for BuildSceneFrame.
std::vector<RpcView> JaxRpcViews();

RpcCoefficients CoefficientsFromGdal(const GDALRPCInfoV2& info);

// Height range of the LiDAR tile (-26.3 m .. 29.2 m) widened by 1 m, as the reference does; test
// only (the method never reads the LiDAR).
inline constexpr double kJaxMinHeightM = -27.3;
inline constexpr double kJaxMaxHeightM = 30.2;

}  // namespace eogs::camera::test

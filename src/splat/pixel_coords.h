// Pixel-centre convention of METHOD §3.1 as used by splat: the centre of pixel i of a raster
// of `size` pixels is at normalised coordinate u = (2i+1)/size − 1, so u = −1 and u = +1 are
// the outer pixel edges, and the continuous pixel coordinate of u is ((u+1)·size − 1)/2.
// TODO(#2): camera/pixel_convention.h becomes the one definition; these then forward to it.
#pragma once

namespace eogs::splat {

// Continuous pixel coordinate (pixel centres at integers) of normalised coordinate u.
inline double PixelFromNormalized(double u, int size) { return ((u + 1.0) * size - 1.0) * 0.5; }
// d pixel / d u.
inline double PixelPerNormalized(int size) { return 0.5 * size; }
// Normalised coordinate of continuous pixel coordinate p.
inline double NormalizedFromPixel(double p, int size) { return (2.0 * p + 1.0) / size - 1.0; }

}  // namespace eogs::splat

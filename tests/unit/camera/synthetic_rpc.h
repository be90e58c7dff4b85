// A synthetic but realistic RPC for tests that must run without the JAX_068 data: a ~1 m GSD,
// 1000 x 1000 px view near Jacksonville, with non-linear terms in every polynomial and an
// off-nadir parallax of `tilt_col` / `tilt_row` (normalised column / row per normalised height).
#pragma once

#include "camera/rpc_model.h"

namespace eogs::camera::test {

inline RpcCoefficients SyntheticRpc(double tilt_col = 0.1, double tilt_row = -0.05) {
  RpcCoefficients rpc;
  rpc.line_off = 500.0;
  rpc.samp_off = 500.0;
  rpc.lat_off = 30.35;
  rpc.long_off = -81.66;
  rpc.height_off = 10.0;
  rpc.line_scale = 1000.0;
  rpc.samp_scale = 1000.0;
  rpc.lat_scale = 0.01;
  rpc.long_scale = 0.01;
  rpc.height_scale = 500.0;
  // Term order 1, L, P, H, LP, LH, PH, L², P², H², PLH, L³, LP², LH², L²P, P³, PH², L²H, P²H, H³.
  rpc.samp_num = {0.002, 1.0,  0.03,  tilt_col, 1e-3, 2e-4,  -3e-4, 2e-3,  -1e-3, 1e-5,
                  1e-5,  1e-4, -2e-5, 3e-6,     4e-5, -1e-5, 2e-6,  -3e-6, 1e-6,  1e-7};
  rpc.samp_den = {1.0,  1e-3, -2e-3, 5e-4, 1e-5, -2e-5, 3e-6, 1e-5, -1e-5, 1e-6,
                  1e-7, 2e-6, -1e-6, 1e-7, 3e-7, -2e-7, 1e-8, 2e-8, -1e-8, 1e-9};
  rpc.line_num = {-0.003, -0.02, -1.0, tilt_row, -2e-3, 1e-4, 4e-4,  -1e-3, 3e-3,  -2e-5,
                  2e-5,   -1e-4, 3e-5, -2e-6,    -5e-5, 2e-5, -1e-6, 4e-6,  -2e-6, -1e-7};
  rpc.line_den = {1.0,   -2e-3, 1e-3, -4e-4, 2e-5,  1e-5, -1e-6, -2e-5, 1e-5, 2e-6,
                  -1e-7, 1e-6,  2e-6, -1e-7, -2e-7, 3e-7, -1e-8, 1e-8,  2e-8, -1e-9};
  return rpc;
}

}  // namespace eogs::camera::test

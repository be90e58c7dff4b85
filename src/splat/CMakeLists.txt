eogs_add_module(NAME splat
  SRCS gaussian_model.cc rasterizer.cc reference_rasterizer.cc bilinear_sampler.cc
  PUBLIC eogs_util Eigen3::Eigen)

eogs_add_module(NAME splat
  SRCS gaussian_model.cc rasterizer.cc reference_rasterizer.cc bilinear_sampler.cc
  PUBLIC eogs_camera eogs_util Eigen3::Eigen)
# GCC 12's AVX-512 intrinsic headers trip -Wmaybe-uninitialized on _mm512_undefined_* (a known
# false positive, GCC bug 105593).
target_compile_options(eogs_splat PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

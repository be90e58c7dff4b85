eogs_add_module(NAME match
  SRCS
    features.cc
    pair_matcher.cc
    epipolar_filter.cc
    tracks.cc
    tie_points.cc
    pointing_correction.cc
    height_range.cc
  PUBLIC eogs_camera eogs_util Eigen3::Eigen
  PRIVATE opencv_core opencv_features2d opencv_flann)

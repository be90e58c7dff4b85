eogs_add_module(NAME flow
  SRCS image_shift.cc
  PUBLIC eogs_util
  PRIVATE opencv_core opencv_imgproc opencv_video)

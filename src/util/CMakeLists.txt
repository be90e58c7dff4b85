execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE EOGS_GIT_SHA OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT EOGS_GIT_SHA)
  set(EOGS_GIT_SHA "unknown")
endif()
configure_file(version.h.in ${PROJECT_BINARY_DIR}/src/util/version.h @ONLY)

eogs_add_module(NAME util
  SRCS atomic_file.cc parallel.cc
  PUBLIC Eigen3::Eigen
  PRIVATE TBB::tbb)

cmake_minimum_required(VERSION 3.24)
project(eogs VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EOGS_BUILD_TESTS "Build the GoogleTest suites" ON)
option(EOGS_WERROR "Treat compiler warnings as errors" OFF)
option(EOGS_ENABLE_ASAN "Build with AddressSanitizer" OFF)
option(EOGS_ENABLE_UBSAN "Build with UndefinedBehaviorSanitizer" OFF)
option(EOGS_NATIVE "Optimise for the build machine (-march=native)" ON)
set(EOGS_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data"
    CACHE PATH "Real data used by tests and benchmarks (never copied into the repository)")

find_package(GDAL CONFIG REQUIRED)
if(GDAL_VERSION VERSION_LESS 3.6)
  message(FATAL_ERROR "eogs needs GDAL >= 3.6, found ${GDAL_VERSION}")
endif()
find_package(PROJ CONFIG REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
if(NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib INTERFACE IMPORTED)
  set_target_properties(GeographicLib::GeographicLib PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${GeographicLib_LIBRARIES}")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d calib3d video)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

include(src/cmake/EogsHelpers.cmake)

if(EOGS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(src)
add_subdirectory(apps)
if(EOGS_BUILD_TESTS)
  add_subdirectory(tests)
endif()

include(FeatureSummary)
feature_summary(WHAT ALL)

cmake_minimum_required(VERSION 3.25)
project(adf VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ADF_WERROR "Treat warnings as errors (CI sets this)" OFF)
option(ADF_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ADF_NATIVE "Optimise for the building CPU (-march=native: AVX2/FMA where present)" ON)
option(ADF_BUILD_TESTS "Build the test suite" ON)
option(ADF_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; tools/fuzz configures it)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AdfTarget)

# Dependencies (Debian packages). Eigen must be found in CONFIG mode before CGAL
# (CGAL ships a FindEigen3 module without the Eigen3::Eigen target).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(ZLIB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(CGAL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# OpenCV's video module (DIS optical flow) for adf validate; cmake/FindOpenCVVideo.cmake.
find_package(OpenCVVideo REQUIRED)

add_subdirectory(src)
add_subdirectory(tools)
add_subdirectory(bench)

if(ADF_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(ADF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

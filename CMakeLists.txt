cmake_minimum_required(VERSION 3.22)
project(org VERSION 0.1.0 LANGUAGES C CXX)

# org: obstacle discovery on reflective ground with one camera.
# One library per source folder (org_<folder>), the `org` command in apps/.
# Layering (who may include whom) is listed in CONTRIBUTING.md.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ccache (when installed) makes rebuilds and CI runs on a warm machine fast;
# scripts/test sets CCACHE_BASEDIR so that clones in other folders share it.
find_program(ORG_CCACHE ccache)
if(ORG_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${ORG_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${ORG_CCACHE})
endif()

option(ORG_BUILD_TESTS "Build the unit and end-to-end tests" ON)
# The sanitizer run leaves the end-to-end tests out (they render and train);
# not building them keeps its build to a few GB of disk instead of ~11.
option(ORG_BUILD_E2E_TESTS "Build the end-to-end tests (*_e2e_test.cc) too" ON)
option(ORG_BUILD_BENCH "Build the benchmarks" ON)
option(ORG_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)
# GCC 12 reports false positives in std::string concatenation (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)
endif()
if(ORG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen assumes glibc's 16-byte-aligned malloc except when __SANITIZE_ADDRESS__
  # is defined; then our instrumented code allocates dynamic matrices with
  # Eigen's handmade aligned malloc (pointer shifted into the block), while
  # Debian's uninstrumented libceres.a frees them with plain free(): ASan's
  # "bad-free" in ceres::Covariance (issue 6). ASan's malloc is 16-byte aligned
  # on x86-64 too, so keep Eigen's allocation the same in both.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs highgui video videoio calib3d features2d ximgproc)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(apriltag REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

include(cmake/OrgTargets.cmake)

include_directories(${CMAKE_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(capture)
add_subdirectory(sim)
add_subdirectory(detect)
add_subdirectory(eval)
add_subdirectory(calib)
add_subdirectory(annotate)
add_subdirectory(apps)

if(ORG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ORG_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

cmake_minimum_required(VERSION 3.22)
project(pcl_dss VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Deep Sliding Shapes (amodal 3D object detection in RGB-D images) as PCL-style pipeline stages")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# ---------------------------------------------------------------------------------------------------------------
# Options. The GPU machine has CUDA, cuDNN and cuBLAS but no PCL, OpenCV or oneDNN: with those three off the build
# still makes pcl_dss_common, pcl_dss_synthetic, the CUDA half of features, pcl_dss_nets and their tests.
include(CheckLanguage)
check_language(CUDA)
if(CMAKE_CUDA_COMPILER)
  set(_dss_cuda_default ON)
else()
  set(_dss_cuda_default OFF)
endif()
option(DSS_WITH_CUDA "Build the CUDA kernels and the cuDNN/cuBLAS backend" ${_dss_cuda_default})
option(DSS_WITH_PCL "Build the PCL-based modules (io, filters, features, segmentation)" ON)
option(DSS_WITH_OPENCV "Use OpenCV for image I/O" ON)
option(DSS_WITH_ONEDNN "Build the oneDNN CPU backend of the nets" ON)
option(DSS_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DSS_BUILD_SAMPLES "Build the sample executables (dss_*)" ON)
option(DSS_BUILD_BENCHMARKS "Build dss_bench (google-benchmark)" ON)
option(DSS_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(DSS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DSS_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

if(DSS_WITH_PCL AND NOT DSS_WITH_OPENCV)
  message(FATAL_ERROR "pcl_dss: the io library (DSS_WITH_PCL) reads images through OpenCV; set DSS_WITH_OPENCV=ON")
endif()

if(DSS_WITH_CUDA)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES "90-real;90-virtual")
  endif()
  enable_language(CUDA)
  set(CMAKE_CUDA_STANDARD 17)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
  find_package(CUDAToolkit REQUIRED)
  find_package(CUDNN REQUIRED)
endif()

# ---------------------------------------------------------------------------------------------------------------
# Dependencies (all from Debian packages; see README).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP)
find_package(Threads REQUIRED)
if(DSS_WITH_PCL)
  # libpcl-dev pulls VTK; no PCL component used here needs it.
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
  find_package(PCL 1.12 REQUIRED COMPONENTS common io filters sample_consensus segmentation kdtree search features)
  unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)
endif()
if(DSS_WITH_OPENCV)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
endif()
if(DSS_WITH_ONEDNN)
  find_package(dnnl REQUIRED)
endif()
if(DSS_BUILD_SAMPLES OR DSS_BUILD_TESTS)
  find_package(CLI11 QUIET CONFIG)
  if(NOT CLI11_FOUND)
    find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
    add_library(CLI11::CLI11 INTERFACE IMPORTED)
    target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
  endif()
endif()

include(DssHelpers)

# ---------------------------------------------------------------------------------------------------------------
# Modules (see ../shared/DESIGN.md for who may depend on whom).
add_subdirectory(pcl_dss)
if(DSS_WITH_PCL)
  add_subdirectory(filters)
endif()
add_subdirectory(features)
if(DSS_WITH_PCL)
  add_subdirectory(segmentation)
endif()
add_subdirectory(nets)
if(DSS_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(DSS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(DSS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

# ---------------------------------------------------------------------------------------------------------------
# Every library follows the dependency rules of cmake/DssDependencyRules.cmake (a forbidden link stops here), and the
# installed CMake package loads components one by one: find_package(pcl_dss COMPONENTS common io) then link
# pcl_dss::common, pcl_dss::io (cmake/DssPackage.cmake).
include(DssDependencyRules)
dss_enforce_link_rules()
include(DssPackage)
dss_install_package(${CMAKE_INSTALL_LIBDIR}/cmake/pcl_dss)
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pcl_dss/models)

message(STATUS "pcl_dss: CUDA=${DSS_WITH_CUDA} PCL=${DSS_WITH_PCL} OpenCV=${DSS_WITH_OPENCV} oneDNN=${DSS_WITH_ONEDNN} "
               "tests=${DSS_BUILD_TESTS} samples=${DSS_BUILD_SAMPLES} sanitize=${DSS_SANITIZE}")

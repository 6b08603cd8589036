# pcl_dss_features_core: the PCL-free CPU TSDF (Eigen + OpenMP) and the TSDFVolume type; always built.
# pcl_dss_features_cuda: the CUDA TSDF (raw-pointer kernels in cuda/) on the GPU runtime (pcl_dss_gpu: its context's
# stream, device buffers, error checks), built with DSS_WITH_CUDA; needs no PCL.
# pcl_dss_features: TSDFEstimation<PointT> (PCL-style), built with DSS_WITH_PCL.
set(_dss_features_inc ${CMAKE_CURRENT_SOURCE_DIR}/../include)

dss_add_library(features_core
  SOURCES tsdf_volume.cpp tsdf_core.cpp
  PUBLIC_DEPS pcl_dss::common Eigen3::Eigen)
target_include_directories(pcl_dss_features_core PUBLIC $<BUILD_INTERFACE:${_dss_features_inc}>)
if(OpenMP_CXX_FOUND)
  target_link_libraries(pcl_dss_features_core PRIVATE OpenMP::OpenMP_CXX)
endif()
install(DIRECTORY ${_dss_features_inc}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

if(DSS_WITH_CUDA)
  dss_add_library(features_cuda
    SOURCES tsdf_cuda.cpp cuda/tsdf_kernels.cu
    PUBLIC_DEPS pcl_dss::features_core pcl_dss::gpu CUDA::cudart)
  target_include_directories(pcl_dss_features_cuda PUBLIC $<BUILD_INTERFACE:${_dss_features_inc}>)
  # the CPU core and the kernels share tsdf_kernel.h; no FMA contraction so that both round the same way
  target_compile_options(pcl_dss_features_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-fmad=false -Xcompiler=-Wall,-Wextra>)
endif()

if(DSS_WITH_PCL)
  dss_add_library(features
    SOURCES tsdf_estimation.cpp
    PUBLIC_DEPS pcl_dss::features_core ${PCL_COMMON_LIBRARIES})
  target_include_directories(pcl_dss_features PUBLIC $<BUILD_INTERFACE:${_dss_features_inc}>)
  if(TARGET pcl_dss_features_cuda)
    target_link_libraries(pcl_dss_features PRIVATE pcl_dss::features_cuda)
    target_compile_definitions(pcl_dss_features PRIVATE DSS_FEATURES_WITH_CUDA=1)
  endif()
endif()

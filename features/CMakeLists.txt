# pcl_dss_features (PCL-style TSDFEstimation) and pcl_dss_features_cuda (raw-array CUDA kernels).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/CMakeLists.txt)
  add_subdirectory(src)
endif()

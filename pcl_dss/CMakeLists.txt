# pcl_dss_common, pcl_dss_synthetic (Eigen only) and pcl_dss_io (PCL, OpenCV, JSON).
add_subdirectory(common)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synthetic/CMakeLists.txt)
  add_subdirectory(synthetic)
endif()
if(DSS_WITH_PCL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/io/CMakeLists.txt)
  add_subdirectory(io)
endif()

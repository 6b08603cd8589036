# pcl_dss_nets: tensors, layers, oneDNN and cuDNN backends, specs, weights, solver.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/CMakeLists.txt)
  add_subdirectory(src)
endif()
# pcl_dss_recognition: the Detector (PCL-style) above pcl_dss_nets; needs PCL
if(DSS_WITH_PCL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/recognition/CMakeLists.txt)
  add_subdirectory(recognition)
endif()

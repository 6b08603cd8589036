# pcl_dss_nets: tensors, layers, oneDNN and cuDNN backends, specs, weights, solver.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/CMakeLists.txt)
  add_subdirectory(src)
endif()

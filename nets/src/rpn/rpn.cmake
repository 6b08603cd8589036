# The RPN of pcl_dss_nets (nets/src/rpn): model folders, the PCL-free RegionProposalNetwork core and RPNTrainer.
# Included by nets/src/CMakeLists.txt. Needs the TSDF core and the synthetic generator (both PCL-free); the CUDA
# TSDF when it is built (device-to-device feeding of the net's input).
file(GLOB _dss_rpn_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
target_sources(pcl_dss_nets PRIVATE ${_dss_rpn_srcs})
target_link_libraries(pcl_dss_nets PUBLIC pcl_dss::features_core pcl_dss::synthetic Threads::Threads)
if(TARGET pcl_dss_features_cuda)
  target_link_libraries(pcl_dss_nets PRIVATE pcl_dss::features_cuda)
  # the TSDF-to-input builder shared by the RPN and the ORN (nets/src/tsdf_input.cpp)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/tsdf_input.cpp PROPERTIES COMPILE_DEFINITIONS
                              DSS_NETS_WITH_CUDA_TSDF=1)
endif()

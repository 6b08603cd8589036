# The ORN of pcl_dss_nets (nets/src/orn): model folders, the PCL-free ObjectRecognitionNetwork core (and its
# trainer). Included by nets/src/CMakeLists.txt after rpn.cmake, which links the TSDF core, the synthetic generator
# and the CUDA TSDF that both use (nets/src/tsdf_input.cpp).
file(GLOB _dss_orn_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
target_sources(pcl_dss_nets PRIVATE ${_dss_orn_srcs})

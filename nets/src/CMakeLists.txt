# pcl_dss_nets: tensors, the net (spec parser, memory planner), weights I/O, solver; layers/<type>/ holds each layer
# type's device-neutral description and its CPU (plain loops, oneDNN) and CUDA implementations, layers/registry.cpp
# the table of types; cpu/ the CPU backend; the CUDA backend (nets-gpu) comes in through cuda/cuda.cmake.
file(GLOB _dss_nets_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cpu/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/layers/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/layers/*/*.cpp)
# each layer's CUDA implementation (layers/<type>/<type>_cuda.cpp) comes in through cuda/cuda.cmake
list(FILTER _dss_nets_srcs EXCLUDE REGEX "_cuda\\.cpp$")
dss_add_library(nets
  SOURCES ${_dss_nets_srcs}
  PUBLIC_DEPS pcl_dss_common Eigen3::Eigen nlohmann_json::nlohmann_json)
# dss_add_library is called from nets/src, so the public include folder nets/include is added here
target_include_directories(pcl_dss_nets PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../include>
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/../include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(OpenMP_CXX_FOUND)
  target_link_libraries(pcl_dss_nets PRIVATE OpenMP::OpenMP_CXX)
endif()
if(DSS_WITH_ONEDNN)
  target_link_libraries(pcl_dss_nets PRIVATE DNNL::dnnl)
  target_compile_definitions(pcl_dss_nets PRIVATE DSS_NETS_WITH_ONEDNN)
endif()
if(DSS_WITH_CUDA)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cuda/cuda.cmake OPTIONAL)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/rpn/rpn.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/orn/orn.cmake)

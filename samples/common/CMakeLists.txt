# dss_tool_support: what every tool shares (messages, progress, threads, the common flags); tsdf_pictures.h is a
# header of pictures for dss_tsdf and dss_demo.
add_library(dss_tool_support STATIC tool_support.cpp)
target_include_directories(dss_tool_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dss_tool_support PUBLIC pcl_dss_common CLI11::CLI11 Threads::Threads)
dss_target_warnings(dss_tool_support)

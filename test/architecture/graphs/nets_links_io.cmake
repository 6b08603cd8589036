# expect: pcl_dss_nets links pcl_dss_io, which its rule forbids
# the nets must build where PCL and OpenCV do not exist: pcl_dss_io is above them
include(${CMAKE_CURRENT_LIST_DIR}/good.cmake)
list(APPEND DSS_GRAPH_nets pcl_dss::io)

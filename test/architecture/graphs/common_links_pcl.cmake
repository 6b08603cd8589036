# expect: pcl_dss_common links PCL:common, which its rule forbids
# pcl_dss_common is Eigen only
include(${CMAKE_CURRENT_LIST_DIR}/good.cmake)
list(APPEND DSS_GRAPH_common pcl_common)

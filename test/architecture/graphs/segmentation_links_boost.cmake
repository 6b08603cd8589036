# expect: pcl_dss_segmentation links Boost, which its rule forbids
# PCL's own third-party libraries come through PCL's imported targets, never linked by name
include(${CMAKE_CURRENT_LIST_DIR}/good.cmake)
list(APPEND DSS_GRAPH_segmentation Boost::system)

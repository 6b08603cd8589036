# expect: pcl_dss_nets links OpenCV:core \(through pcl_dss_features_core\)
# a private OpenCV link of features_core reaches the nets through it (found by walking the graph)
include(${CMAKE_CURRENT_LIST_DIR}/good.cmake)
list(APPEND DSS_GRAPH_features_core "$<LINK_ONLY:opencv_core>")

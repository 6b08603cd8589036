# expect: pcl_dss_widgets has no rule
# a new library needs its row in the rules
include(${CMAKE_CURRENT_LIST_DIR}/good.cmake)
list(APPEND DSS_GRAPH_LIBRARIES widgets)
set(DSS_GRAPH_widgets pcl_dss_common)

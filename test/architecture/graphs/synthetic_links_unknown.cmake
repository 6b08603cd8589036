# expect: pcl_dss_synthetic links 'libfoo_bar', which dss_link_item_kind\(\) does not know
# a link item the check cannot classify is an error, not a pass
include(${CMAKE_CURRENT_LIST_DIR}/good.cmake)
list(APPEND DSS_GRAPH_synthetic libfoo_bar)

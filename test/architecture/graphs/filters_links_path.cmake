# expect: pcl_dss_filters links the library path /usr/lib/libOpenNI.so
# what ${PCL_LIBRARIES} brings: a raw path of this machine, which the installed package would name
include(${CMAKE_CURRENT_LIST_DIR}/good.cmake)
list(APPEND DSS_GRAPH_filters /usr/lib/libOpenNI.so)

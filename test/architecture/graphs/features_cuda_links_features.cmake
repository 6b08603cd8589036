# expect: pcl_dss_features_cuda links pcl_dss_features, which its rule forbids
# the CUDA half of features must not link the PCL class above it
include(${CMAKE_CURRENT_LIST_DIR}/good.cmake)
list(APPEND DSS_GRAPH_features_cuda pcl_dss_features)

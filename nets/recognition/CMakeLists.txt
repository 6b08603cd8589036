# pcl_dss_recognition: the PCL-style detection stage above pcl_dss_nets: Detector<PointT> (gravity and room ->
# RegionProposalNetwork -> ObjectRecognitionNetwork -> boxes). Needs PCL (the preprocessing stage of filters).
dss_add_library(recognition
  SOURCES src/detector.cpp
  PUBLIC_DEPS pcl_dss_nets pcl_dss_filters pcl_dss_common Eigen3::Eigen ${PCL_COMMON_LIBRARIES})

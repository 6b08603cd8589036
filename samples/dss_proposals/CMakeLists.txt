# dss_proposals: RPN proposals for SUN RGB-D frame folders or held-out synthetic scenes, as detections-schema JSON
# (the rows dss_3dss --evaluate --proposals NAME=FOLDER joins) and pictures. Needs io and filters (PCL, OpenCV).
if(TARGET pcl_dss_nets AND TARGET pcl_dss_io AND TARGET pcl_dss_filters AND TARGET pcl_dss_synthetic)
  dss_add_sample(dss_proposals SOURCES dss_proposals.cpp
                 DEPS pcl_dss::nets pcl_dss::io pcl_dss::filters pcl_dss::synthetic opencv_core opencv_imgproc
                      nlohmann_json::nlohmann_json)
  target_include_directories(dss_proposals SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
endif()

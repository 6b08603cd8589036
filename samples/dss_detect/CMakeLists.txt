# dss_detect: Deep Sliding Shapes detections for a frame, a folder of frames or a dataset (the Detector of
# pcl_dss_recognition): JSON detections, the boxes on the colour image, a bird's-eye picture, PLY files. Needs PCL
# and OpenCV (io, filters, recognition).
if(TARGET pcl_dss_recognition AND TARGET pcl_dss_io)
  dss_add_sample(dss_detect SOURCES dss_detect.cpp
                 DEPS pcl_dss::recognition pcl_dss::io dss_tool_support opencv_core nlohmann_json::nlohmann_json)
  target_include_directories(dss_detect SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
endif()

# dss_synth: synthetic SUN RGB-D-layout datasets and their statistics. Needs the synthetic and io libraries (the
# dataset code is pcl_dss_synthetic's, <pcl/dss/synthetic/dataset.h>; the SUN RGB-D coding pcl_dss_io's).
if(TARGET pcl_dss_synthetic AND TARGET pcl_dss_io)
  dss_add_sample(dss_synth SOURCES dss_synth.cpp
                 DEPS pcl_dss::synthetic pcl_dss::io dss_tool_support nlohmann_json::nlohmann_json opencv_core
                      opencv_imgproc)
  target_include_directories(dss_synth SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
endif()

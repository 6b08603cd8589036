# dss_synth: synthetic SUN RGB-D-layout datasets and their statistics. Needs the synthetic and io libraries.
if(TARGET pcl_dss_synthetic AND TARGET pcl_dss_io)
  # the dataset layer (frame folders with side information, statistics) is shared with test/synthetic
  add_library(dss_synth_dataset STATIC synth_dataset.cpp)
  target_include_directories(dss_synth_dataset PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(dss_synth_dataset SYSTEM PUBLIC ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(dss_synth_dataset PUBLIC pcl_dss::synthetic pcl_dss::io opencv_core
                        PRIVATE nlohmann_json::nlohmann_json)
  dss_target_warnings(dss_synth_dataset)
  dss_add_sample(dss_synth SOURCES dss_synth.cpp
                 DEPS dss_synth_dataset dss_tool_support nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
endif()

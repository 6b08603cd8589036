# dss_eval: detection AP of methods' detections JSON folders against a dataset's ground truth (19- and 10-class
# tables at 3D IoU 0.25 and 0.5, precision-recall PNGs). Needs the io library (frames, detections JSON, PNG).
if(TARGET pcl_dss_io)
  dss_add_sample(dss_eval SOURCES dss_eval.cpp eval_report.cpp pr_plots.cpp
                 DEPS pcl_dss::io dss_tool_support nlohmann_json::nlohmann_json opencv_core opencv_imgproc
                      Threads::Threads)
  target_include_directories(dss_eval SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
endif()

# dss_eval end to end (included from CMakeLists.txt): test_dss_eval makes a few dss_synth frames, writes methods'
# detections folders and runs dss_eval on them (AP 1 for the ground truth, AP as averagePrecision for a method
# with misses, bad inputs).
if(TARGET dss_eval AND TARGET dss_synth)
  dss_add_gtest(test_dss_eval SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_dss_eval.cpp
                DEPS pcl_dss_io pcl_dss_common nlohmann_json::nlohmann_json)
  target_include_directories(test_dss_eval SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(test_dss_eval PRIVATE DSS_EVAL_EXE="$<TARGET_FILE:dss_eval>"
                                                   DSS_SYNTH_EXE="$<TARGET_FILE:dss_synth>")
  add_dependencies(test_dss_eval dss_eval dss_synth)
endif()

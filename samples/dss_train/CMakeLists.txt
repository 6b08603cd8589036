# dss_train: training of the DSS networks (rpn, orn) and their held-out evaluation (eval-rpn, eval-orn). Needs only
# pcl_dss_nets and the tools' support library (PCL-free: it builds on the GPU machine); with pcl_dss_io it also
# writes the loss-curve PNG (dss_train plot).
if(TARGET pcl_dss_nets)
  set(_srcs dss_train.cpp training_run.cpp eval_rpn.cpp train_orn.cpp eval_orn.cpp)
  if(TARGET pcl_dss_io)
    list(APPEND _srcs loss_plot.cpp)
  endif()
  dss_add_sample(dss_train SOURCES ${_srcs} DEPS pcl_dss::nets dss_tool_support nlohmann_json::nlohmann_json Threads::Threads)
  if(TARGET pcl_dss_io)
    target_link_libraries(dss_train PRIVATE pcl_dss::io opencv_imgproc) # the loss plot draws with OpenCV
    target_include_directories(dss_train SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
    target_compile_definitions(dss_train PRIVATE DSS_TRAIN_WITH_IO=1)
  endif()
endif()

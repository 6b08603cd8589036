# The tools' front end: the preprocessing stage (cloud -> gravity -> room) against the two stages by hand, on frames
# read with the tools' input loader.
if(TARGET pcl_dss_filters AND TARGET pcl_dss_io)
  dss_add_gtest(test_preprocessing SOURCES test_preprocessing.cpp DEPS pcl_dss_filters pcl_dss_io)
endif()
# The tools end to end where no module's suite covers them: dss_demo on the synthetic frame it makes itself (the
# README's demo command), and bad input that must fail with a one-line reason and leave no output folder behind.
if(TARGET dss_demo)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/dss_demo_out)
  add_test(NAME dss_demo.synthetic_frame
           COMMAND sh -c "rm -rf '${_out}' && $<TARGET_FILE:dss_demo> --output '${_out}' --quiet && \
for f in summary.json cloud_upright.pcd tsdf.npy tsdf.png birdseye.png; do test -s '${_out}'/$f || exit 1; done && \
grep -q '\"stages\"' '${_out}/summary.json' && echo demo-outputs-present")
  set_tests_properties(dss_demo.synthetic_frame PROPERTIES PASS_REGULAR_EXPRESSION "demo-outputs-present")
  dss_add_bad_input_test(NAME dss_demo.bad_input_leaves_no_output TOOL dss_demo INPUT ${CMAKE_CURRENT_LIST_FILE}
                         EXPECT "CMakeLists\\.txt: ")
endif()
# dss_tool_support: thread count, thread pool and the common flags
if(TARGET dss_tool_support)
  dss_add_gtest(test_tool_support SOURCES test_tool_support.cpp DEPS dss_tool_support)
endif()
# dss_train's loss plot (samples/dss_train/loss_plot.cpp, compiled into dss_train where pcl_dss_io is built)
if(TARGET dss_train AND TARGET pcl_dss_io)
  dss_add_gtest(test_loss_plot SOURCES test_loss_plot.cpp ${PROJECT_SOURCE_DIR}/samples/dss_train/loss_plot.cpp
                DEPS pcl_dss_io pcl_dss_common opencv_imgproc nlohmann_json::nlohmann_json)
  target_include_directories(test_loss_plot PRIVATE ${PROJECT_SOURCE_DIR}/samples/dss_train)
  target_include_directories(test_loss_plot SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
endif()
# The tools read --input through FrameSource: its kinds and errors reach the user as one line, before any output.
if(DEFINED ENV{DSS_TEST_DATA_DIR})
  set(_data $ENV{DSS_TEST_DATA_DIR})
else()
  set(_data ${PROJECT_SOURCE_DIR}/../shared/data)
endif()
include(${CMAKE_CURRENT_LIST_DIR}/bad_inputs.cmake)
if(TARGET dss_align)
  dss_add_bad_input_test(NAME dss_align.bad_input_leaves_no_output TOOL dss_align INPUT ${CMAKE_CURRENT_LIST_FILE}
                         EXPECT "CMakeLists\\.txt: not a SUN RGB-D frame folder")
  if(EXISTS ${_data}/sunrgbd)
    dss_add_bad_input_test(NAME dss_align.folder_of_frames_is_not_one_frame TOOL dss_align INPUT ${_data}/sunrgbd
                           EXPECT "holds 2 frames")
  endif()
endif()
if(TARGET dss_tsdf AND EXISTS ${_data}/rgbd_pairs/TUM_depth.png)
  add_test(NAME dss_tsdf.depth_png_needs_intrinsics
           COMMAND dss_tsdf --input ${_data}/rgbd_pairs/TUM_depth.png --output ${CMAKE_CURRENT_BINARY_DIR}/never.npy)
  set_tests_properties(dss_tsdf.depth_png_needs_intrinsics PROPERTIES PASS_REGULAR_EXPRESSION
                       "TUM_depth\\.png: a depth PNG needs intrinsics")
endif()
if(TARGET dss_3dss AND EXISTS ${_data}/sunrgbd)
  # a folder of frames, every CPU thread: both real frames, one line each
  add_test(NAME dss_3dss.folder_of_frames_all_threads
           COMMAND dss_3dss --input ${_data}/sunrgbd --output ${CMAKE_CURRENT_BINARY_DIR}/dss_3dss_folder --threads 0
                   --pictures 0)
  set_tests_properties(dss_3dss.folder_of_frames_all_threads PROPERTIES PASS_REGULAR_EXPRESSION
                       "2 frame\\(s\\).*\\[2/2\\]")
  add_test(NAME dss_3dss.no_cuda_device COMMAND dss_3dss --input ${_data}/sunrgbd --output never --device cuda)
  set_tests_properties(dss_3dss.no_cuda_device PROPERTIES PASS_REGULAR_EXPRESSION "--device: cuda not in \\{cpu\\}")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/dss_eval.cmake)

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

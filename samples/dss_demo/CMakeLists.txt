# dss_demo: the pipeline as far as it exists, end to end, on a synthetic frame it makes itself or a SUN RGB-D folder.
# The README's first command runs it. Needs io, synthetic, filters and features (PCL, OpenCV); segmentation adds the
# 3D Selective Search stage where it is built.
if(TARGET pcl_dss_io AND TARGET pcl_dss_synthetic AND TARGET pcl_dss_filters AND TARGET pcl_dss_features)
  dss_add_sample(dss_demo SOURCES dss_demo.cpp
                 DEPS pcl_dss::io pcl_dss::synthetic pcl_dss::filters pcl_dss::features dss_tool_support opencv_core
                      opencv_imgproc nlohmann_json::nlohmann_json)
  target_include_directories(dss_demo SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
  if(TARGET pcl_dss_segmentation)
    target_link_libraries(dss_demo PRIVATE pcl_dss::segmentation)
    target_compile_definitions(dss_demo PRIVATE DSS_DEMO_WITH_SEGMENTATION)
  endif()
endif()

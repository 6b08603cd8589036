# dss_3dss: 3D Selective Search proposals for SUN RGB-D frame folders (or in-memory synthetic scenes) and the
# proposal evaluation table. Needs the segmentation and io libraries (PCL, OpenCV).
if(TARGET pcl_dss_segmentation AND TARGET pcl_dss_io)
  dss_add_sample(dss_3dss SOURCES dss_3dss.cpp
                 DEPS pcl_dss::segmentation pcl_dss::io dss_tool_support nlohmann_json::nlohmann_json opencv_core opencv_imgproc
                      Threads::Threads)
  target_include_directories(dss_3dss SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
  if(TARGET pcl_dss_synthetic)
    target_link_libraries(dss_3dss PRIVATE pcl_dss::synthetic)
    target_compile_definitions(dss_3dss PRIVATE DSS_HAVE_SYNTHETIC=1)
  endif()
endif()

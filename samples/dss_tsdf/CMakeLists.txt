# dss_tsdf: TSDF volume of a SUN RGB-D frame folder or an organised PCD, as .tsdf/.npy plus PLY and PNG pictures.
# Needs the PCL-style features library and the io library (PCL, OpenCV); skipped where they are not built.
if(TARGET pcl_dss_features AND TARGET pcl_dss_io)
  dss_add_sample(dss_tsdf SOURCES dss_tsdf.cpp DEPS pcl_dss::features pcl_dss::io dss_tool_support opencv_core
                 opencv_imgproc)
  target_include_directories(dss_tsdf SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
endif()

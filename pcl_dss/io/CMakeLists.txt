# pcl_dss_io: SUN RGB-D frames, NYU/TUM pairs, PCD clouds, depth-to-cloud, result writers (JSON, PCD, PLY, PNG),
# the tools' input loader (FrameSource).
dss_add_library(io
  SOURCES src/image.cpp src/sunrgbd.cpp src/rgbd_pairs.cpp src/depth_image_to_point_cloud.cpp
          src/writers.cpp src/frame_source.cpp
  PUBLIC_DEPS pcl_dss_common ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES} opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
# libjpeg (the one OpenCV decodes with): a check pass that turns its corrupt-data warnings into errors
find_package(JPEG QUIET)
if(JPEG_FOUND)
  target_link_libraries(pcl_dss_io PRIVATE JPEG::JPEG)
  target_compile_definitions(pcl_dss_io PRIVATE DSS_HAVE_LIBJPEG=1)
endif()

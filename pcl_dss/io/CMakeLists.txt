# pcl_dss_io: SUN RGB-D frames, NYU/TUM pairs, PCD clouds, depth-to-cloud, result writers (JSON, PCD, PLY, PNG),
# the tools' input loader (FrameSource).
dss_add_library(io
  SOURCES src/image.cpp src/sunrgbd.cpp src/rgbd_pairs.cpp src/depth_image_to_point_cloud.cpp
          src/writers.cpp src/frame_source.cpp
  PUBLIC_DEPS pcl_dss_common ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES} opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)

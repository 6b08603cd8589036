if(TARGET pcl_dss_io)
  dss_add_gtest(test_io
    SOURCES test_image.cpp test_sunrgbd.cpp test_rgbd_pairs.cpp
            test_depth_image_to_point_cloud.cpp test_writers.cpp test_frame_source.cpp
    DEPS pcl_dss_io ${PCL_SAMPLE_CONSENSUS_LIBRARIES} ${PCL_SEGMENTATION_LIBRARIES} opencv_imgcodecs opencv_imgproc
         nlohmann_json::nlohmann_json)
endif()

dss_add_library(common
  SOURCES src/box.cpp src/camera.cpp src/classes.cpp src/iou.cpp src/nms.cpp src/anchors.cpp src/evaluation.cpp src/half.cpp
    src/strings.cpp src/atomic_file.cpp src/anchor_occupancy.cpp src/rpn_targets.cpp src/rpn_proposals.cpp
    src/detection_postprocess.cpp src/class_size_stats.cpp src/class_layout.cpp
  PUBLIC_DEPS Eigen3::Eigen)
if(OpenMP_CXX_FOUND)
  target_link_libraries(pcl_dss_common PRIVATE OpenMP::OpenMP_CXX)
endif()

# pcl_dss_synthetic: synthetic indoor RGB-D scenes with amodal ground truth (Eigen and pcl_dss_common only, so it
# builds on the GPU machine where the trainers draw scenes from it in memory).
dss_add_library(synthetic
  SOURCES src/ray_caster.cpp src/sensor_model.cpp src/furniture.cpp src/furniture_pieces.cpp src/furnish.cpp src/room_shell.cpp
          src/scene_generator.cpp
  PUBLIC_DEPS pcl_dss_common Eigen3::Eigen)

# pcl_dss_synthetic: synthetic indoor RGB-D scenes with amodal ground truth and the synthetic dataset's bookkeeping
# (Eigen and pcl_dss_common only, plus the header-only JSON library the nets use too, so it builds on the GPU
# machine where the trainers draw scenes from it in memory). Image coding comes in through dataset::DatasetCodec.
dss_add_library(synthetic
  SOURCES src/ray_caster.cpp src/sensor_model.cpp src/furniture.cpp src/furniture_pieces.cpp src/furnish.cpp src/room_shell.cpp
          src/scene_generator.cpp src/dataset.cpp src/dataset_stats.cpp
  PUBLIC_DEPS pcl_dss_common Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

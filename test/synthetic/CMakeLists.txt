if(TARGET pcl_dss_synthetic)
  dss_add_gtest(test_synthetic
    SOURCES test_ray_caster.cpp test_sensor_model.cpp test_scene_generator.cpp test_dss_synth_dataset.cpp
    DEPS pcl_dss_synthetic nlohmann_json::nlohmann_json)
endif()
# dss_synth (samples/dss_synth) and the dataset code on the SUN RGB-D coding: written datasets, determinism,
# statistics; needs the io library
if(TARGET dss_synth)
  dss_add_gtest(test_dss_synth SOURCES test_dss_synth.cpp test_dss_synth_faults.cpp
                DEPS pcl_dss_synthetic pcl_dss_io nlohmann_json::nlohmann_json)
  target_compile_definitions(test_dss_synth PRIVATE DSS_SYNTH_EXE="$<TARGET_FILE:dss_synth>")
  add_dependencies(test_dss_synth dss_synth)
endif()

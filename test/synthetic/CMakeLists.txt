if(TARGET pcl_dss_synthetic)
  dss_add_gtest(test_synthetic
    SOURCES test_ray_caster.cpp test_sensor_model.cpp test_scene_generator.cpp
    DEPS pcl_dss_synthetic)
endif()
# dss_synth (samples/dss_synth): written datasets, determinism, statistics; needs the io library
if(TARGET dss_synth AND TARGET dss_synth_dataset)
  dss_add_gtest(test_dss_synth SOURCES test_dss_synth.cpp DEPS dss_synth_dataset nlohmann_json::nlohmann_json)
  target_compile_definitions(test_dss_synth PRIVATE DSS_SYNTH_EXE="$<TARGET_FILE:dss_synth>")
  add_dependencies(test_dss_synth dss_synth)
endif()

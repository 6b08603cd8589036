if(TARGET pcl_dss_synthetic)
  dss_add_gtest(test_synthetic
    SOURCES test_ray_caster.cpp test_sensor_model.cpp test_scene_generator.cpp
    DEPS pcl_dss_synthetic)
endif()

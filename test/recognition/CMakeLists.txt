# test_recognition: one file per public header of pcl_dss_recognition.
if(NOT TARGET pcl_dss_recognition)
  return()
endif()
dss_add_gtest(test_recognition SOURCES test_detector.cpp DEPS pcl_dss_recognition pcl_dss_synthetic)

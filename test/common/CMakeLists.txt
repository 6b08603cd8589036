# test_common: one test file per public header of pcl_dss/common (test_<header>.cpp).
if(NOT TARGET pcl_dss_common)
  return()
endif()
file(GLOB _dss_common_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
dss_add_gtest(test_common SOURCES ${_dss_common_tests} DEPS pcl_dss_common)

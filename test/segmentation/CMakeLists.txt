# test_segmentation: one file per public header of pcl_dss_segmentation.
if(NOT TARGET pcl_dss_segmentation)
  return()
endif()
set(_deps pcl_dss_segmentation)
set(_defs)
if(TARGET pcl_dss_io)
  list(APPEND _deps pcl_dss_io)
  list(APPEND _defs DSS_HAVE_IO=1)
endif()
dss_add_gtest(test_segmentation
  SOURCES test_hierarchical_grouping.cpp test_selective_search_3d.cpp
  DEPS ${_deps})
target_compile_definitions(test_segmentation PRIVATE ${_defs})

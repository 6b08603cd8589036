# test_filters: one file per public header of pcl_dss_filters.
if(NOT TARGET pcl_dss_filters)
  return()
endif()
set(_deps pcl_dss_filters)
set(_defs)
if(TARGET pcl_dss_io)
  list(APPEND _deps pcl_dss_io)
  list(APPEND _defs DSS_HAVE_IO=1)
endif()
if(TARGET pcl_dss_synthetic)
  list(APPEND _deps pcl_dss_synthetic)
  list(APPEND _defs DSS_HAVE_SYNTHETIC=1)
endif()
dss_add_gtest(test_filters
  SOURCES test_manhattan.cpp test_gravity_core.cpp test_gravity_alignment.cpp test_room_orientation.cpp test_sampling.cpp
          test_upright_sample.cpp
  DEPS ${_deps})
target_compile_definitions(test_filters PRIVATE ${_defs})

# dss_align end to end on the real frames of ../shared/data (exit status and the one-line report).
if(TARGET dss_align)
  if(DEFINED ENV{DSS_TEST_DATA_DIR})
    set(_data $ENV{DSS_TEST_DATA_DIR})
  else()
    set(_data ${PROJECT_SOURCE_DIR}/../shared/data)
  endif()
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/dss_align_out)
  if(EXISTS ${_data}/sunrgbd/b3do_img_0063)
    add_test(NAME dss_align.sunrgbd_frame
             COMMAND dss_align --input ${_data}/sunrgbd/b3do_img_0063 --output ${_out})
    set_tests_properties(dss_align.sunrgbd_frame PROPERTIES PASS_REGULAR_EXPRESSION "deg from the dataset's Rtilt")
    add_test(NAME dss_align.depth_png_tum
             COMMAND dss_align --input ${_data}/rgbd_pairs/TUM_depth.png --depth-format tum --fx 525 --fy 525
                     --cx 319.5 --cy 239.5 --color ${_data}/rgbd_pairs/TUM_color.png --output ${_out})
    add_test(NAME dss_align.depth_png_without_intrinsics
             COMMAND dss_align --input ${_data}/rgbd_pairs/TUM_depth.png --output ${_out})
    set_tests_properties(dss_align.depth_png_without_intrinsics PROPERTIES WILL_FAIL TRUE)
    add_test(NAME dss_align.pcd COMMAND dss_align --input ${_data}/pcd/table_scene_mug_stereo_textured.pcd
                                                  --output ${_out})
  endif()
  add_test(NAME dss_align.missing_input COMMAND dss_align --input ${_out}/no_such_frame --output ${_out})
  set_tests_properties(dss_align.missing_input PROPERTIES WILL_FAIL TRUE)
endif()

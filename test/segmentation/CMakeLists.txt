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
if(TARGET pcl_dss_synthetic)
  list(APPEND _deps pcl_dss_synthetic)
  list(APPEND _defs DSS_HAVE_SYNTHETIC=1)
endif()
dss_add_gtest(test_segmentation
  SOURCES test_hierarchical_grouping.cpp test_selective_search_core.cpp test_selective_search_3d.cpp
  DEPS ${_deps})
target_compile_definitions(test_segmentation PRIVATE ${_defs})

# dss_3dss end to end: --model JSON with strategies on the real frame, and clear errors for bad strategies.
if(TARGET dss_3dss)
  if(DEFINED ENV{DSS_TEST_DATA_DIR})
    set(_data $ENV{DSS_TEST_DATA_DIR})
  else()
    set(_data ${PROJECT_SOURCE_DIR}/../shared/data)
  endif()
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/dss_3dss_out)
  set(_models ${CMAKE_CURRENT_BINARY_DIR}/dss_3dss_models)
  file(WRITE ${_models}/strategies.json
       "{\"strategies\": [{\"color_space\": \"lab\", \"graph_k\": 500, \"split_fraction\": 0.02, "
       "\"cluster_split_fraction\": 0.02}, {\"color_space\": \"HSV\"}], \"weightings\": [[1, 0, 0, 0], [1, 1, 1, 1]]}\n")
  file(WRITE ${_models}/bad_colour_space.json "{\"strategies\": [{\"color_space\": \"ycrcb\"}]}\n")
  file(WRITE ${_models}/bad_fraction.json "{\"strategies\": [{\"split_fraction\": 0}]}\n")
  file(WRITE ${_models}/old_graph_k.json "{\"graph_k\": 500}\n")
  if(EXISTS ${_data}/sunrgbd/b3do_img_0063)
    add_test(NAME dss_3dss.model_strategies
             COMMAND dss_3dss --input ${_data}/sunrgbd/b3do_img_0063 --output ${_out} --model ${_models}/strategies.json
                     --pictures 0)
    set_tests_properties(dss_3dss.model_strategies PROPERTIES PASS_REGULAR_EXPRESSION "[0-9]+ proposals .* 4 hierarchies")
  endif()
  # the --model file is read and checked before any frame: these need neither data nor the synthetic generator
  add_test(NAME dss_3dss.model_bad_fraction
           COMMAND dss_3dss --input ${_models} --output ${_out} --model ${_models}/bad_fraction.json)
  set_tests_properties(dss_3dss.model_bad_fraction PROPERTIES PASS_REGULAR_EXPRESSION
                       "bad_fraction\\.json.*strategies\\[0\\]\\.split_fraction must be finite and > 0")
  add_test(NAME dss_3dss.model_bad_colour_space
           COMMAND dss_3dss --input ${_models} --output ${_out} --model ${_models}/bad_colour_space.json)
  set_tests_properties(dss_3dss.model_bad_colour_space PROPERTIES PASS_REGULAR_EXPRESSION
                       "unknown colour space \"ycrcb\" \\(expected rgb, hsv or lab\\)")
  add_test(NAME dss_3dss.model_old_graph_k
           COMMAND dss_3dss --input ${_models} --output ${_out} --model ${_models}/old_graph_k.json)
  set_tests_properties(dss_3dss.model_old_graph_k PROPERTIES PASS_REGULAR_EXPRESSION
                       "\"graph_k\" is now per initial segmentation")
  # a bad --input fails before the output folder is made: no empty folder is left behind
  dss_add_bad_input_test(NAME dss_3dss.bad_input_leaves_no_output TOOL dss_3dss INPUT ${_models}/strategies.json
                         EXPECT "strategies\\.json: not a folder")
endif()

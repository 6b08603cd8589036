# One gtest binary per module (test/<module>/), one test file per public header.
# Data tests read ../shared/data (override with DSS_TEST_DATA_DIR); GPU tests skip where no GPU is present.
include(GoogleTest)
find_package(GTest REQUIRED)
# dss_add_bad_input_test(NAME name TOOL target [INPUT path] [OUTPUT_FILE name] [ARGS arg...] EXPECT regex):
# TOOL [--input INPUT] --output <a fresh folder>[/OUTPUT_FILE] [ARGS] must fail, print EXPECT and leave that folder
# uncreated.
function(dss_add_bad_input_test)
  cmake_parse_arguments(A "" "NAME;TOOL;INPUT;EXPECT;OUTPUT_FILE" "ARGS" ${ARGN})
  set(_never ${CMAKE_CURRENT_BINARY_DIR}/${A_NAME}_never)
  set(_cmd "$<TARGET_FILE:${A_TOOL}>")
  if(DEFINED A_INPUT)
    string(APPEND _cmd " --input '${A_INPUT}'")
  endif()
  if(A_OUTPUT_FILE)
    string(APPEND _cmd " --output '${_never}/${A_OUTPUT_FILE}'")
  else()
    string(APPEND _cmd " --output '${_never}'")
  endif()
  foreach(_a ${A_ARGS})
    string(APPEND _cmd " '${_a}'")
  endforeach()
  add_test(NAME ${A_NAME}
           COMMAND sh -c "rm -rf '${_never}'; if ${_cmd} 2>&1; then exit 1; fi; test ! -e '${_never}' && echo no-output-left")
  set_tests_properties(${A_NAME} PROPERTIES PASS_REGULAR_EXPRESSION "${A_EXPECT}.*no-output-left")
endfunction()

file(GLOB _dss_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_d ${_dss_test_dirs})
  if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
  endif()
endforeach()

# One gtest binary per module (test/<module>/), one test file per public header.
# Data tests read ../shared/data (override with DSS_TEST_DATA_DIR); GPU tests skip where no GPU is present.
include(GoogleTest)
find_package(GTest REQUIRED)
# dss_add_bad_input_test(NAME name TOOL target INPUT path EXPECT regex): TOOL --input INPUT --output <a fresh folder>
# must fail, print EXPECT and leave that folder uncreated.
function(dss_add_bad_input_test)
  cmake_parse_arguments(A "" "NAME;TOOL;INPUT;EXPECT" "" ${ARGN})
  set(_never ${CMAKE_CURRENT_BINARY_DIR}/${A_NAME}_never)
  add_test(NAME ${A_NAME}
           COMMAND sh -c "rm -rf '${_never}'; if $<TARGET_FILE:${A_TOOL}> --input '${A_INPUT}' --output '${_never}' \
2>&1; then exit 1; fi; test ! -e '${_never}' && echo no-output-left")
  set_tests_properties(${A_NAME} PROPERTIES PASS_REGULAR_EXPRESSION "${A_EXPECT}.*no-output-left")
endfunction()

file(GLOB _dss_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_d ${_dss_test_dirs})
  if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
  endif()
endforeach()

# One gtest binary per module (test/<module>/), one test file per public header.
# Data tests read ../shared/data (override with DSS_TEST_DATA_DIR); GPU tests skip where no GPU is present.
include(GoogleTest)
find_package(GTest REQUIRED)
file(GLOB _dss_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_d ${_dss_test_dirs})
  if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
  endif()
endforeach()

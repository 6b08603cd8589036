# Each sample lives in samples/<name>/ with its own CMakeLists.txt (dss_add_sample).
file(GLOB _dss_sample_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_d ${_dss_sample_dirs})
  if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
  endif()
endforeach()

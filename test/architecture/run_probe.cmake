# cmake -DPROBE=<probe project> -DWORK=<folder> -DCMAKE_DIR=<cmake/> -DCXX=<compiler> -P run_probe.cmake
# The configure-time check on real targets: the probe configures as it is and stops once nets links io.
foreach(bad OFF ON)
  file(REMOVE_RECURSE ${WORK}/${bad})
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${PROBE} -B ${WORK}/${bad} -DCMAKE_CXX_COMPILER=${CXX}
                          -DDSS_CMAKE_DIR=${CMAKE_DIR} -DBAD=${bad}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(all "${out}${err}")
  if(NOT bad AND (NOT rc EQUAL 0 OR NOT all MATCHES "3 libraries checked, no forbidden dependency"))
    message(FATAL_ERROR "link rules probe: the good probe did not configure (${rc}):\n${all}")
  elseif(bad AND (rc EQUAL 0 OR NOT all MATCHES "pcl_dss_nets links pcl_dss_io, which its rule forbids"))
    message(FATAL_ERROR "link rules probe: nets linking io was not stopped (${rc}):\n${all}")
  endif()
endforeach()
message(STATUS "link rules probe: the good probe configures, nets linking io stops the configure")

# cmake -DRULES=<DssDependencyRules.cmake> -DGRAPH=<graph> [-DEXPECT=<regex>] -P run_check.cmake
# Without EXPECT the check must accept GRAPH; with it, the check must reject GRAPH and print EXPECT.
execute_process(COMMAND ${CMAKE_COMMAND} -DGRAPH=${GRAPH} -P ${RULES} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
set(all "${out}${err}")
if(NOT DEFINED EXPECT)
  if(NOT rc EQUAL 0 OR NOT all MATCHES "[1-9][0-9]* libraries checked, no forbidden dependency")
    message(FATAL_ERROR "link rules: ${GRAPH} should pass but the check said (${rc}):\n${all}")
  endif()
  message(STATUS "link rules: ${GRAPH} passes:\n${all}")
else()
  if(rc EQUAL 0)
    message(FATAL_ERROR "link rules: ${GRAPH} should be rejected ('${EXPECT}') but passed:\n${all}")
  endif()
  if(NOT all MATCHES "${EXPECT}")
    message(FATAL_ERROR "link rules: ${GRAPH} was rejected without '${EXPECT}':\n${all}")
  endif()
  message(STATUS "link rules: ${GRAPH} rejected as it should be:\n${all}")
endif()

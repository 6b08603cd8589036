# cmake -DRULES=<DssDependencyRules.cmake> -DOUT=<fresh .dot> -DCOMMITTED=<docs/images/architecture.dot> -P ...
# The committed picture source must be what the rules draw today.
execute_process(COMMAND ${CMAKE_COMMAND} -DDOT=${OUT} -P ${RULES} RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "architecture picture: drawing the rules failed (${rc}):\n${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${COMMITTED} RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "architecture picture: ${COMMITTED} is not what cmake/DssDependencyRules.cmake draws "
                      "(${OUT}); run scripts/architecture_graph.sh and commit docs/images/architecture.*")
endif()
message(STATUS "architecture picture: ${COMMITTED} matches the rules")

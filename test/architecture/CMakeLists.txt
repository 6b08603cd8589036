# The dependency rules (cmake/DssDependencyRules.cmake): the build's own link graph must follow them, and the check
# must reject graphs that break them (graphs/: a good graph of the intended layout and one bad change per file).
set(_rules ${PROJECT_SOURCE_DIR}/cmake/DssDependencyRules.cmake)
set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run_check.cmake)
set(_graphs ${CMAKE_CURRENT_SOURCE_DIR}/graphs)

# dss_add_link_rules_test(<name> <graph file> [<regex the rejection must print>])
function(dss_add_link_rules_test name graph)
  set(_expect "")
  if(ARGC GREATER 2)
    set(_expect "-DEXPECT=${ARGV2}")
  endif()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DRULES=${_rules} -DGRAPH=${graph} ${_expect} -P ${_run})
  set_tests_properties(${name} PROPERTIES LABELS "architecture")
endfunction()

dss_add_link_rules_test(architecture_link_rules ${PROJECT_BINARY_DIR}/dss_link_graph.cmake)
dss_add_link_rules_test(architecture_link_rules_good_graph ${_graphs}/good.cmake)
# every other graph breaks one rule; its first line "# expect: <regex>" is what the rejection must say
file(GLOB _bad_graphs CONFIGURE_DEPENDS ${_graphs}/*.cmake)
list(REMOVE_ITEM _bad_graphs ${_graphs}/good.cmake)
foreach(_g ${_bad_graphs})
  file(STRINGS ${_g} _expect LIMIT_COUNT 1 REGEX "^# expect: ")
  if(NOT _expect)
    message(FATAL_ERROR "[test/architecture] ${_g}: the first line must be '# expect: <regex>'")
  endif()
  string(REGEX REPLACE "^# expect: " "" _expect "${_expect}")
  get_filename_component(_case ${_g} NAME_WE)
  dss_add_link_rules_test(architecture_rejects_${_case} ${_g} "${_expect}")
endforeach()

# the picture in docs/architecture.md is drawn from these rules: its committed source must match them
# (scripts/architecture_graph.sh regenerates both)
add_test(NAME architecture_picture_current
         COMMAND ${CMAKE_COMMAND} -DRULES=${_rules} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/architecture.dot
                 -DCOMMITTED=${PROJECT_SOURCE_DIR}/docs/images/architecture.dot
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_picture.cmake)
set_tests_properties(architecture_picture_current PROPERTIES LABELS "architecture")

# the same check at configure time on real targets (a probe project declared with dss_add_library)
add_test(NAME architecture_configure_stops_forbidden_link
         COMMAND ${CMAKE_COMMAND} -DPROBE=${CMAKE_CURRENT_SOURCE_DIR}/probe -DWORK=${CMAKE_CURRENT_BINARY_DIR}/probe
                 -DCMAKE_DIR=${PROJECT_SOURCE_DIR}/cmake -DCXX=${CMAKE_CXX_COMPILER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_probe.cmake)
set_tests_properties(architecture_configure_stops_forbidden_link PROPERTIES LABELS "architecture")

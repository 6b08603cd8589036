# Installs this build into a temporary prefix and builds a tiny downstream project against it with
# find_package(pcl_dss): the exported CMake package is tested the way users consume it.
add_test(NAME downstream_find_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX=${CMAKE_CXX_COMPILER} -DWITH_PCL=${DSS_WITH_PCL}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_downstream.cmake)
set_tests_properties(downstream_find_package PROPERTIES TIMEOUT 900 LABELS "install")

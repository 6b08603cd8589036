# A tiny project declared with the project's own helpers, so the configure-time check runs on real targets:
# with -DBAD=ON pcl_dss_nets links pcl_dss_io from another directory (CMake then records ::@ markers around the item)
# and the configure must stop naming that link.
cmake_minimum_required(VERSION 3.22)
project(dss_link_rules_probe LANGUAGES CXX)
list(APPEND CMAKE_MODULE_PATH ${DSS_CMAKE_DIR})
include(DssHelpers)
file(WRITE ${CMAKE_BINARY_DIR}/probe.cpp "int probe () { return 1; }\n")
dss_add_library(common SOURCES ${CMAKE_BINARY_DIR}/probe.cpp)
dss_add_library(io SOURCES ${CMAKE_BINARY_DIR}/probe.cpp PUBLIC_DEPS pcl_dss::common)
dss_add_library(nets SOURCES ${CMAKE_BINARY_DIR}/probe.cpp PRIVATE_DEPS pcl_dss_common)
add_subdirectory(sub)
include(DssDependencyRules)
dss_enforce_link_rules()

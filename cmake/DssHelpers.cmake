# Helpers shared by every module: one way to declare a library, a test binary and a sample.
include(GNUInstallDirs)

# Under AddressSanitizer Eigen stops assuming that glibc's malloc is 16-byte aligned (Memory.h checks
# __SANITIZE_ADDRESS__) and frees with its own aligned_free, while the distribution's PCL libraries (built without
# ASan) allocate point-cloud storage with plain malloc: a cloud filled inside libpcl_* and freed in our code then
# looks like a heap-buffer-overflow. Keep Eigen's allocation scheme the same as PCL's in sanitizer and fuzz builds.
if(DSS_SANITIZE OR DSS_BUILD_FUZZERS)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

if(DSS_SANITIZE)
  set(_dss_san -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_options("$<$<COMPILE_LANGUAGE:CXX>:${_dss_san}>") # quoted: the list stays inside the genex
  add_link_options(${_dss_san})
endif()

if(DSS_BUILD_FUZZERS)
  # coverage instrumentation for every library the fuzz targets link
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fsanitize=fuzzer-no-link,address,undefined>)
endif()

# Warnings on for our own code (third-party headers come in as SYSTEM).
function(dss_target_warnings tgt)
  target_compile_options(${tgt} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wno-unknown-pragmas>)
  if(DSS_WARNINGS_AS_ERRORS)
    target_compile_options(${tgt} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
  endif()
endfunction()

# dss_export_library(<target> [COMPONENT <component>]): installs <target> and exports it as pcl_dss::<name> (<name>:
# the target's name without "pcl_dss_") in the package component <component> (default: <name>). Each component has
# its own export file, pcl_dss_<component>Targets.cmake, which find_package(pcl_dss COMPONENTS <component>) loads
# after the components and third-party packages its targets link (cmake/DssPackage.cmake reads them from the link
# graph). The dependency rules (cmake/DssDependencyRules.cmake) check every target registered here.
function(dss_export_library tgt)
  cmake_parse_arguments(A "" "COMPONENT" "" ${ARGN})
  string(REGEX REPLACE "^pcl_dss_" "" _name ${tgt})
  if(NOT A_COMPONENT)
    set(A_COMPONENT ${_name})
  endif()
  if(NOT A_COMPONENT MATCHES "^[a-z][a-z0-9_]*$")
    message(FATAL_ERROR "[dss_export_library] ${CMAKE_CURRENT_LIST_FILE}: component name '${A_COMPONENT}' of "
                        "${tgt} must be lower case letters, digits and '_'")
  endif()
  get_property(_components GLOBAL PROPERTY DSS_COMPONENTS)
  if(NOT A_COMPONENT IN_LIST _components)
    set_property(GLOBAL APPEND PROPERTY DSS_COMPONENTS ${A_COMPONENT})
  endif()
  set_property(GLOBAL APPEND PROPERTY DSS_COMPONENT_TARGETS_${A_COMPONENT} ${tgt})
  set_property(GLOBAL APPEND PROPERTY DSS_LIBRARIES ${tgt})
  set_target_properties(${tgt} PROPERTIES EXPORT_NAME ${_name} DSS_COMPONENT ${A_COMPONENT})
  install(TARGETS ${tgt} EXPORT pcl_dss_${A_COMPONENT}Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# dss_add_library(<name> SOURCES ... [COMPONENT <component>] [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# makes target pcl_dss_<name> (alias pcl_dss::<name>), public include dir ./include, installed and exported as the
# package component <component> (default <name>; see dss_export_library). A new library is this one call plus its
# row in cmake/DssDependencyRules.cmake (what it may link); docs/architecture.md says where things go.
function(dss_add_library name)
  cmake_parse_arguments(A "" "COMPONENT" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(tgt pcl_dss_${name})
  add_library(${tgt} ${A_SOURCES})
  add_library(pcl_dss::${name} ALIAS ${tgt})
  set_target_properties(${tgt} PROPERTIES CUDA_SEPARABLE_COMPILATION OFF)
  target_include_directories(${tgt} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${tgt} PUBLIC ${A_PUBLIC_DEPS} PRIVATE ${A_PRIVATE_DEPS})
  target_compile_features(${tgt} PUBLIC cxx_std_17)
  dss_target_warnings(${tgt})
  dss_export_library(${tgt} COMPONENT "${A_COMPONENT}") # empty: the default, <name>
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include)
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endfunction()

# dss_add_gtest(<binary> SOURCES ... DEPS ...): one gtest binary, tests discovered at test time.
# Tests find ../shared/data through the DSS_TEST_DATA_DIR environment variable (default: <source>/../shared/data).
function(dss_add_gtest name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main Threads::Threads)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test)
  target_compile_definitions(${name} PRIVATE DSS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  dss_target_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "DSS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# dss_add_sample(<name> SOURCES ... DEPS ...): an executable in samples/, installed.
function(dss_add_sample name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS} CLI11::CLI11)
  dss_target_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

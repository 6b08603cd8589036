# cmake -P script: install BUILD_DIR into WORK_DIR/prefix, then
#  1. the installed export files must name no absolute path outside the prefix;
#  2. the full consumer (SOURCE_DIR, find_package(pcl_dss) with no components) configures, builds and runs;
#  3. a common-only consumer (components/) configures, builds and runs where PCL, OpenCV, oneDNN, CUDA, cuDNN and
#     nlohmann_json cannot be found (CMAKE_DISABLE_FIND_PACKAGE_<X>: a REQUIRED find of any of them is an error), and
#     the same environment rejects a consumer of io (so it really hides them) and leaves out an optional io;
#  4. asking for features, nets or an optional segmentation loads what they link and nothing else; asking for a
#     component that does not exist fails, naming it.
# (lists given to components/ are comma-separated: run() would split a ';' list into separate arguments)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "downstream: '${ARGN}' failed (${rc}):\n${out}\n${err}")
  endif()
endfunction()
set(prefix ${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# 1. no absolute paths in the export files (their own files are named from ${_IMPORT_PREFIX})
file(GLOB exports ${prefix}/lib*/cmake/pcl_dss/pcl_dss*Targets*.cmake)
list(LENGTH exports n)
if(n LESS 2)
  message(FATAL_ERROR "downstream: no per-component export files under ${prefix} (found '${exports}')")
endif()
foreach(f ${exports})
  file(STRINGS ${f} lines REGEX "INTERFACE_|IMPORTED_")
  foreach(line ${lines})
    if(line MATCHES "[\";](/[^\";]*)")
      message(FATAL_ERROR "downstream: ${f} names the absolute path ${CMAKE_MATCH_1}:\n${line}")
    endif()
  endforeach()
endforeach()
message(STATUS "downstream: ${n} export files, no absolute path in them")

set(configure ${CMAKE_COMMAND} -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${prefix})
# 2. the full consumer
run(${configure} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -DWITH_PCL=${WITH_PCL})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/downstream_app)
message(STATUS "downstream: find_package(pcl_dss) project built and ran")

# 3. common only, with everything but Eigen hidden
set(hidden "")
foreach(p PCL OpenCV dnnl CUDAToolkit CUDNN nlohmann_json)
  list(APPEND hidden -DCMAKE_DISABLE_FIND_PACKAGE_${p}=ON)
endforeach()
set(components ${SOURCE_DIR}/../components)
run(${configure} ${hidden} -S ${components} -B ${WORK_DIR}/common -DDSS_WANT=common -DDSS_LOADED=common
    "-DDSS_NOT_LOADED=synthetic,io,gpu,filters,features_core,features,nets")
run(${CMAKE_COMMAND} --build ${WORK_DIR}/common)
run(${WORK_DIR}/common/components_app)
message(STATUS "downstream: a consumer of common alone built and ran without PCL, OpenCV, oneDNN, CUDA, cuDNN, JSON")
if(WITH_PCL)
  execute_process(COMMAND ${configure} ${hidden} -S ${components} -B ${WORK_DIR}/io_hidden -DDSS_WANT=io
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0 OR NOT "${out}${err}" MATCHES "PCL")
    message(FATAL_ERROR "downstream: with PCL hidden a consumer of io configured (${rc}): the hiding does not work\n"
                        "${out}\n${err}")
  endif()
  message(STATUS "downstream: the same environment rejects a consumer of io, as it should")
  run(${configure} ${hidden} -S ${components} -B ${WORK_DIR}/io_optional -DDSS_WANT=common -DDSS_OPTIONAL=io
      -DDSS_LOADED=common -DDSS_NOT_LOADED=io)
  message(STATUS "downstream: and leaves out io when it is an optional component")
endif()

# 4. components bring what they link, nothing more
if(WITH_PCL)
  run(${configure} -S ${components} -B ${WORK_DIR}/features -DDSS_WANT=features
      "-DDSS_LOADED=features,features_core,common" "-DDSS_NOT_LOADED=synthetic,filters,segmentation,nets")
  run(${configure} -S ${components} -B ${WORK_DIR}/segmentation_optional -DDSS_WANT=common
      -DDSS_OPTIONAL=segmentation "-DDSS_LOADED=common,io,filters,segmentation" "-DDSS_NOT_LOADED=nets")
endif()
run(${configure} -S ${components} -B ${WORK_DIR}/nets -DDSS_WANT=nets "-DDSS_LOADED=nets,common"
    "-DDSS_NOT_LOADED=io,filters,features,segmentation")
message(STATUS "downstream: COMPONENTS features / nets / optional segmentation loaded their dependencies only")
execute_process(COMMAND ${configure} -S ${components} -B ${WORK_DIR}/nosuch -DDSS_WANT=nosuch
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT "${out}${err}" MATCHES "pcl_dss has no component 'nosuch'")
  message(FATAL_ERROR "downstream: COMPONENTS nosuch did not fail naming the component (${rc}):\n${out}\n${err}")
endif()
message(STATUS "downstream: COMPONENTS nosuch fails naming the component")

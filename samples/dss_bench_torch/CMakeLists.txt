# dss_bench_torch: the paper's RPN forward on our CPU backend and on libtorch, side by side, same weights.
# Built only where libtorch is installed (Debian: libtorch-dev, optional in scripts/install_deps.sh); the library
# never depends on it.
if(NOT TARGET pcl_dss_nets OR NOT DSS_WITH_ONEDNN)
  return()
endif()
find_package(Torch QUIET CONFIG)
if(NOT Torch_FOUND AND NOT TORCH_FOUND)
  message(STATUS "pcl_dss: libtorch not found, dss_bench_torch is not built (apt-get install libtorch-dev)")
  return()
endif()
dss_add_sample(dss_bench_torch SOURCES dss_bench_torch.cpp DEPS pcl_dss_nets ${TORCH_LIBRARIES})
target_include_directories(dss_bench_torch PRIVATE ${PROJECT_SOURCE_DIR}/samples/dss_bench)
# libtorch's headers are not -Wextra clean: treat them as system headers
target_include_directories(dss_bench_torch SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_compile_definitions(dss_bench_torch PRIVATE DSS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The CUDA backend of pcl_dss_nets (nets-gpu): included by nets/src/CMakeLists.txt when DSS_WITH_CUDA.
# cuDNN graph API for convolutions, cuBLASLt for fc layers, own kernels (kernels/, by family) for the rest;
# raw-pointer ops in cuda_ops.h, the layers' CUDA implementations in ../layers/<type>/<type>_cuda.cpp,
# makeCUDABackend in cuda_backend.cpp, Tensor's device hooks in device_memory.cpp.
# Streams, handles, workspaces, plan caches, the allocator and the error checks come from pcl_dss_gpu.
file(GLOB _dss_nets_cuda_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp ${CMAKE_CURRENT_LIST_DIR}/kernels/*.cu
     ${CMAKE_CURRENT_LIST_DIR}/../layers/*/*_cuda.cpp)
target_sources(pcl_dss_nets PRIVATE ${_dss_nets_cuda_srcs})
target_link_libraries(pcl_dss_nets PRIVATE pcl_dss::gpu CUDA::cudart CUDA::cublasLt CUDNN::cudnn)
target_compile_definitions(pcl_dss_nets PRIVATE DSS_NETS_WITH_CUDA)
file(GLOB _dss_nets_kernels CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/kernels/*.cu)
set_source_files_properties(${_dss_nets_kernels} PROPERTIES COMPILE_OPTIONS
  "$<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr;-Xcompiler=-Wall,-Wextra>")

# pcl_dss_nets_cuda: what links the GPU backend (the benchmark glob keys bench_nets_cuda.cpp on this target).
add_library(pcl_dss_nets_cuda INTERFACE)
add_library(pcl_dss::nets_cuda ALIAS pcl_dss_nets_cuda)
target_link_libraries(pcl_dss_nets_cuda INTERFACE pcl_dss_nets pcl_dss::gpu CUDA::cudart)
target_compile_definitions(pcl_dss_nets_cuda INTERFACE DSS_NETS_WITH_CUDA)
dss_export_library(pcl_dss_nets_cuda)

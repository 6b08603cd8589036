# The CUDA backend of pcl_dss_nets (nets-gpu): included by nets/src/CMakeLists.txt when DSS_WITH_CUDA.
# cuDNN graph API for convolutions, cuBLASLt for fc layers, own kernels for the rest; raw-pointer ops in
# cuda_ops.h, Layer classes and makeCUDABackend in cuda_layers.cpp, Tensor's device hooks in device_memory.cpp.
file(GLOB _dss_nets_cuda_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cu ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
target_sources(pcl_dss_nets PRIVATE ${_dss_nets_cuda_srcs})
target_link_libraries(pcl_dss_nets PRIVATE CUDA::cudart CUDA::cublas CUDA::cublasLt CUDNN::cudnn)
target_compile_definitions(pcl_dss_nets PRIVATE DSS_NETS_WITH_CUDA)
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/kernels.cu PROPERTIES COMPILE_OPTIONS
  "$<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr;-Xcompiler=-Wall,-Wextra>")

# pcl_dss_nets_cuda: what links the GPU backend (the benchmark glob keys bench_nets_cuda.cpp on this target).
add_library(pcl_dss_nets_cuda INTERFACE)
add_library(pcl_dss::nets_cuda ALIAS pcl_dss_nets_cuda)
target_link_libraries(pcl_dss_nets_cuda INTERFACE pcl_dss_nets CUDA::cudart)
target_compile_definitions(pcl_dss_nets_cuda INTERFACE DSS_NETS_WITH_CUDA)
dss_export_library(pcl_dss_nets_cuda)

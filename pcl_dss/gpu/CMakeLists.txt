# pcl_dss_gpu: the GPU runtime shared by features and nets: a context per device (stream, cuDNN and cuBLASLt
# handles, workspaces, per-library state such as plan caches), the counting device allocator and DeviceBuffer, the
# device probe and CUDA error checks. CUDA libraries only (plus pcl_dss_common's error types); public headers
# include no CUDA header.
dss_add_library(gpu
  SOURCES src/device.cpp src/memory.cpp src/context.cpp src/options.cpp
  PUBLIC_DEPS pcl_dss::common
  PRIVATE_DEPS CUDA::cudart CUDA::cublasLt CUDNN::cudnn)

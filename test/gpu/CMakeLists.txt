# test_gpu: the GPU runtime (contexts, allocator, options); the device tests skip where no GPU is present, the
# option and probe tests run everywhere.
if(TARGET pcl_dss_gpu)
  dss_add_gtest(test_gpu SOURCES test_context.cpp test_memory.cpp test_options.cpp DEPS pcl_dss::gpu CUDA::cudart)
endif()

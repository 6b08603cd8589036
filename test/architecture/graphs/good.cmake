# The layout of ../shared/DESIGN.md as CMake holds it: link items as LINK_LIBRARIES / INTERFACE_LINK_LIBRARIES list
# them (::@ directory markers, $<LINK_ONLY:...> for static libraries' private links). The check must accept it; each
# other file here breaks one rule.
set(DSS_GRAPH_LIBRARIES common synthetic io gpu filters features_core features_cuda features segmentation nets
                        nets_cuda recognition)
set(DSS_GRAPH_common Eigen3::Eigen OpenMP::OpenMP_CXX "$<LINK_ONLY:OpenMP::OpenMP_CXX>")
set(DSS_GRAPH_synthetic pcl_dss_common Eigen3::Eigen)
set(DSS_GRAPH_io pcl_dss_common pcl_dss_synthetic pcl_common pcl_io opencv_core "$<LINK_ONLY:opencv_imgproc>"
                 "$<LINK_ONLY:opencv_imgcodecs>" "$<LINK_ONLY:nlohmann_json::nlohmann_json>")
set(DSS_GRAPH_gpu pcl_dss::common "$<LINK_ONLY:CUDA::cudart>" "$<LINK_ONLY:CUDA::cublasLt>"
                  "$<LINK_ONLY:CUDNN::cudnn>")
set(DSS_GRAPH_filters pcl_dss_common pcl_dss_io Eigen3::Eigen pcl_common pcl_filters "$<LINK_ONLY:pcl_features>"
                      "$<LINK_ONLY:pcl_sample_consensus>" "$<LINK_ONLY:pcl_search>" "$<LINK_ONLY:pcl_segmentation>"
                      "::@(0x55d0c0a1b2c0)" "$<LINK_ONLY:OpenMP::OpenMP_CXX>" "::@")
set(DSS_GRAPH_features_core pcl_dss::common Eigen3::Eigen "$<LINK_ONLY:OpenMP::OpenMP_CXX>")
set(DSS_GRAPH_features_cuda pcl_dss::features_core pcl_dss::gpu CUDA::cudart)
set(DSS_GRAPH_features pcl_dss::features_core pcl_common "$<LINK_ONLY:pcl_dss::features_cuda>" pcl_dss::io)
set(DSS_GRAPH_segmentation pcl_dss_common pcl_dss_io pcl_dss_filters Eigen3::Eigen pcl_common pcl_segmentation
                           "$<LINK_ONLY:pcl_features>" "$<LINK_ONLY:opencv_ximgproc>")
set(DSS_GRAPH_nets pcl_dss_common Eigen3::Eigen nlohmann_json::nlohmann_json pcl_dss::synthetic
                   pcl_dss::features_core "$<LINK_ONLY:pcl_dss::features_cuda>" "$<LINK_ONLY:pcl_dss::gpu>"
                   "$<LINK_ONLY:DNNL::dnnl>" "$<LINK_ONLY:CUDA::cublas>" "$<LINK_ONLY:CUDNN::cudnn>")
set(DSS_GRAPH_nets_cuda pcl_dss_nets CUDA::cudart)
set(DSS_GRAPH_recognition pcl_dss::nets pcl_dss::features pcl_dss::filters pcl_dss::io pcl_common)

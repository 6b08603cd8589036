# pcl_dss_segmentation: SelectiveSearch3D (the 3D Selective Search baseline) on a PCL-free grouping core.
find_package(OpenCV REQUIRED COMPONENTS core imgproc ximgproc)
dss_add_library(segmentation
  SOURCES hierarchical_grouping.cpp selective_search_core.cpp selective_search_3d.cpp
  PUBLIC_DEPS pcl_dss_common pcl_dss_io pcl_dss_filters Eigen3::Eigen ${PCL_COMMON_LIBRARIES}
              ${PCL_SEGMENTATION_LIBRARIES}
  PRIVATE_DEPS ${PCL_FEATURES_LIBRARIES} opencv_core opencv_imgproc opencv_ximgproc)
# the public headers live in segmentation/include (this file is in segmentation/src)
target_include_directories(pcl_dss_segmentation PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../include>
                                                       $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(pcl_dss_segmentation SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/../include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

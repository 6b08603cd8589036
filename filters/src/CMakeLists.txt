# pcl_dss_filters: GravityAlignment (a pcl::Filter) and RoomOrientation, on a PCL-free Manhattan-frame core.
dss_add_library(filters
  SOURCES manhattan.cpp gravity_core.cpp room_core.cpp surface_normals.cpp gravity_alignment.cpp room_orientation.cpp
          preprocessing.cpp
  PUBLIC_DEPS pcl_dss_common Eigen3::Eigen ${PCL_COMMON_LIBRARIES} ${PCL_FILTERS_LIBRARIES}
  PRIVATE_DEPS ${PCL_FEATURES_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
               ${PCL_SEGMENTATION_LIBRARIES})
# the public headers live in filters/include (this file is in filters/src)
target_include_directories(pcl_dss_filters PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
if(OpenMP_CXX_FOUND)
  target_link_libraries(pcl_dss_filters PRIVATE OpenMP::OpenMP_CXX)
endif()
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/../include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

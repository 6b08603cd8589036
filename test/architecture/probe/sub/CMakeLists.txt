if(BAD)
  target_link_libraries(pcl_dss_nets PRIVATE pcl_dss::io)
endif()

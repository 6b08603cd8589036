# dss_align: gravity alignment and room orientation of one RGB-D frame (SUN RGB-D folder, depth PNG + intrinsics,
# or PCD), and the synthetic-scene evaluation of both (--eval-synthetic N). Needs the filters and io libraries;
# the evaluation mode is compiled in where pcl_dss_synthetic exists.
if(TARGET pcl_dss_filters AND TARGET pcl_dss_io)
  set(_deps pcl_dss::filters pcl_dss::io dss_tool_support)
  if(TARGET pcl_dss_synthetic)
    list(APPEND _deps pcl_dss_synthetic)
  endif()
  dss_add_sample(dss_align SOURCES dss_align.cpp DEPS ${_deps} nlohmann_json::nlohmann_json)
  target_include_directories(dss_align SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  if(TARGET pcl_dss_synthetic)
    target_compile_definitions(dss_align PRIVATE DSS_HAVE_SYNTHETIC=1)
  endif()
endif()

target_sources(navspace PRIVATE ${CMAKE_CURRENT_LIST_DIR}/vertical.cpp ${CMAKE_CURRENT_LIST_DIR}/body_frame.cpp)
# vertical.cpp defines PCL_NO_PRECOMPILE and hides the sample consensus templates it includes:
# it must stay a translation unit of its own.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/vertical.cpp PROPERTIES
  SKIP_UNITY_BUILD_INCLUSION ON SKIP_PRECOMPILE_HEADERS ON)

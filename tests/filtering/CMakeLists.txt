navspace_add_test(filtering_filters_test filters_test.cpp)

# PCL's StatisticalOutlierRemoval is the reference for the statistical filter.
navspace_add_test(filtering_sor_reference_test sor_reference_test.cpp)
target_include_directories(filtering_sor_reference_test PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(filtering_sor_reference_test PRIVATE navspace::sim pcl_common pcl_filters pcl_kdtree pcl_search)

navspace_add_test(regulation_test regulation_test.cpp)
target_link_libraries(regulation_test PRIVATE navspace::dense)

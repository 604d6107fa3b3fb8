navspace_add_test(evaluation_test metrics_test.cpp)
# The test reads the report's JSON back; nlohmann-json is only a private dependency of navspace.
target_link_libraries(evaluation_test PRIVATE nlohmann_json::nlohmann_json)
navspace_add_test(evaluation_targets_test targets_test.cpp)
target_link_libraries(evaluation_targets_test PRIVATE navspace::dense)

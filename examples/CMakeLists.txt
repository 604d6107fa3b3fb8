# Each example runs with no arguments on the built-in world and is registered as a test.
foreach(example build_free_space incremental_mapping)
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE navspace::navspace)
  add_test(NAME example.${example} COMMAND example_${example})
endforeach()

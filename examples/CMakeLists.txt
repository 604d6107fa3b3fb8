# Each example runs with no arguments on the built-in world and is registered as a test.
foreach(example build_free_space incremental_mapping)
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE navspace::navspace navspace::sim)
  add_test(NAME example.${example} COMMAND example_${example})
endforeach()

if(TARGET navspace::ompl AND TARGET navspace::fcl)
  add_executable(example_plan_with_ompl plan_with_ompl.cpp)
  target_link_libraries(example_plan_with_ompl PRIVATE navspace::ompl navspace::fcl navspace::sim)
  add_test(NAME example.plan_with_ompl COMMAND example_plan_with_ompl)
endif()

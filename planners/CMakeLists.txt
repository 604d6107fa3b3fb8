add_subdirectory(ipopt)
add_subdirectory(fcl)
add_subdirectory(ompl)

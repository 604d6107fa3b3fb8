# The integrations with planning and collision libraries, each its own target:
# navspace::fcl (planners/fcl), navspace::ompl (planners/ompl) and the corridor trajectory
# optimizer navspace::trajectory (planners/trajectory).
add_subdirectory(fcl)
add_subdirectory(ompl)
add_subdirectory(trajectory)

# The integrations with planning and collision libraries, each its own target:
# navspace::fcl (planners/fcl) and navspace::ompl (planners/ompl).
add_subdirectory(fcl)
add_subdirectory(ompl)

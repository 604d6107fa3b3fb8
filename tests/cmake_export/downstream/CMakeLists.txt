cmake_minimum_required(VERSION 3.16)
project(navspace_downstream LANGUAGES CXX)
# A planning user: the core, the OMPL and the FCL integrations, nothing else of navspace's
# build (no PCL link-order workaround, no paths of the machine navspace was built on).
find_package(navspace 0.1 REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE navspace::navspace navspace::ompl navspace::fcl)

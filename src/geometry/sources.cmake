target_sources(navspace PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/polytope.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mvie.cpp
  ${CMAKE_CURRENT_LIST_DIR}/chebyshev.cpp
  ${CMAKE_CURRENT_LIST_DIR}/vertices.cpp)

# edge_max: the 2005 baseline tip detector, the edge with the most significant motion.
add_library(tipflow_edge_max STATIC src/edge_max.cpp)
target_include_directories(tipflow_edge_max PUBLIC include)
target_link_libraries(tipflow_edge_max PUBLIC tipflow_tip_voter)

tipflow_add_test(NAME tipflow_edge_max_tests
  SOURCES test/test_edge_max.cpp
  LIBS tipflow_edge_max)

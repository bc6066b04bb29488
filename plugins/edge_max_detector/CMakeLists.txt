# edge_max: the 2005 baseline tip detector, the edge with the most significant motion.
add_library(tipflow_edge_max STATIC src/edge_max.cpp)
target_include_directories(tipflow_edge_max PUBLIC include)
target_link_libraries(tipflow_edge_max PUBLIC tipflow_tip_voter)

# The component, with the same ports as tip_voter.
tipflow_add_component(NAME tipflow_component_edge_max_detector
  SOURCES src/edge_max_component.cpp
  LIBS tipflow_edge_max tipflow_detector_ports)

tipflow_add_test(NAME tipflow_edge_max_tests
  SOURCES test/test_edge_max.cpp
  LIBS tipflow_edge_max)

# The baseline against the multi-scale voter on a recorded sequence with labelled tips;
# needs the edge-motion and sequence packages.
if(TARGET tipflow_edge_motion AND TARGET tipflow_sequence_io)
  add_executable(tipflow_edge_max_bench_compare bench/compare_detectors_bench.cpp)
  target_link_libraries(tipflow_edge_max_bench_compare PRIVATE
    tipflow_tip_voter tipflow_edge_max tipflow_edge_motion tipflow_sequence_io)
  set_target_properties(tipflow_edge_max_bench_compare PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()

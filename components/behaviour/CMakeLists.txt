# The tool-use behaviour: the paper's experiment (§6) as a state machine
# library, chart drawing for the figures, and the component that runs it.
add_library(tipflow_behaviour STATIC src/exploration.cpp src/tool_use.cpp src/plot.cpp)
target_include_directories(tipflow_behaviour PUBLIC include)
target_link_libraries(tipflow_behaviour PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs)

tipflow_add_component(NAME tipflow_component_tool_use_behaviour
  SOURCES src/tool_use_component.cpp
  LIBS tipflow_behaviour tipflow_hal tipflow_controller)

tipflow_add_test(NAME tipflow_behaviour_tests
  SOURCES test/test_exploration.cpp test/test_tool_use.cpp test/test_plot.cpp
  LIBS tipflow_behaviour tipflow_hal)

# The simulation graphs with the real components (every plugin must be built).
tipflow_add_test(NAME tipflow_graph_tests
  SOURCES test/test_graphs.cpp
  LIBS tipflow_framework tipflow_sequence_io yaml-cpp)
add_dependencies(tipflow_graph_tests tipflow_plugins_all tipflow)  # one test runs the tipflow command

# The sea_hal component: the HAL library behind ports and parameters.
tipflow_add_component(NAME tipflow_component_sea_hal
  SOURCES src/sea_hal_component.cpp
  LIBS tipflow_hal)

# Small probe components (command source, state and pose logs, a fixed tip
# estimate) that tests of this and other packages put around real components.
# They live away from lib/tipflow so that real runs never see them.
set(TIPFLOW_COMPONENT_PROBES_DIR ${PROJECT_BINARY_DIR}/tests/plugins/component_probes CACHE INTERNAL "")
add_library(tipflow_component_test_probes MODULE test/probes.cpp)
target_link_libraries(tipflow_component_test_probes PRIVATE tipflow::framework Eigen3::Eigen)
set_target_properties(tipflow_component_test_probes PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${TIPFLOW_COMPONENT_PROBES_DIR}
  CXX_VISIBILITY_PRESET hidden)

# What other packages' component tests share: graph_run.hpp and the probes.
add_library(tipflow_component_test_support INTERFACE)
target_include_directories(tipflow_component_test_support INTERFACE test)
target_link_libraries(tipflow_component_test_support INTERFACE tipflow::framework)
target_compile_definitions(tipflow_component_test_support INTERFACE
  TIPFLOW_COMPONENT_PROBES_DIR="${TIPFLOW_COMPONENT_PROBES_DIR}")

tipflow_add_test(NAME tipflow_hal_component_tests
  SOURCES test/test_sea_hal_component.cpp
  LIBS tipflow_hal tipflow_component_test_support)
add_dependencies(tipflow_hal_component_tests tipflow_component_sea_hal tipflow_component_test_probes)

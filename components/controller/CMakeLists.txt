# tipflow_controller: image-space Jacobian-transpose tool controller (paper §5, eq 10-15).
add_library(tipflow_controller STATIC
  src/geometry.cpp
  src/controller.cpp)
target_include_directories(tipflow_controller PUBLIC include)
target_link_libraries(tipflow_controller PUBLIC Eigen3::Eigen)

tipflow_add_test(NAME tipflow_controller_tests
  SOURCES test/arm_model.cpp test/test_geometry.cpp test/test_step.cpp test/test_convergence.cpp
  LIBS tipflow_controller)
target_include_directories(tipflow_controller_tests PRIVATE test)

add_executable(tipflow_controller_bench_controller bench/controller_bench.cpp test/arm_model.cpp)
target_include_directories(tipflow_controller_bench_controller PRIVATE test)
target_link_libraries(tipflow_controller_bench_controller PRIVATE tipflow_controller)
set_target_properties(tipflow_controller_bench_controller PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# The controller and image_target components (one library: the loop's two ends).
tipflow_add_component(NAME tipflow_component_controller
  SOURCES src/component/controller_component.cpp src/component/image_target_component.cpp
  LIBS tipflow_controller tipflow_hal)

tipflow_add_test(NAME tipflow_controller_component_tests
  SOURCES test/component/test_controller_component.cpp
  LIBS tipflow_controller tipflow_hal tipflow_component_test_support)
add_dependencies(tipflow_controller_component_tests
  tipflow_component_controller tipflow_component_sea_hal tipflow_component_test_probes)

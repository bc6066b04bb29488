# hal: the SEA hardware abstraction, the simulated SEA arm and the Domo robot model.
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)

add_library(tipflow_hal STATIC
  src/urdf_to_kdl.cpp
  src/robot_yaml.cpp
  src/robot_model.cpp
  src/sea_actuator.cpp
  src/sea_hal.cpp
  src/sim_sea_arm.cpp)
target_include_directories(tipflow_hal PUBLIC include PRIVATE src ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(tipflow_hal
  PUBLIC Eigen3::Eigen
  PRIVATE ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model yaml-cpp)
target_compile_definitions(tipflow_hal PUBLIC TIPFLOW_HAL_ROBOTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/robots")

tipflow_add_test(NAME tipflow_hal_tests
  SOURCES test/test_robot_model.cpp test/test_sea_actuator.cpp test/test_sim_sea_arm.cpp
  LIBS tipflow_hal)

add_executable(tipflow_hal_bench_sea bench/sea_bench.cpp)
target_link_libraries(tipflow_hal_bench_sea PRIVATE tipflow_hal)
set_target_properties(tipflow_hal_bench_sea PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_subdirectory(component)

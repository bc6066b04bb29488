# tip_voter: the multi-scale interest point detector of Kemp & Edsinger 2006, section 4.
add_library(tipflow_tip_voter STATIC
  src/params.cpp
  src/prior.cpp
  src/tip_voter.cpp
  src/scale_space_max.cpp
  src/render_planes.cpp
  src/calibration.cpp
  src/calibration_io.cpp
  src/overlay.cpp)
target_include_directories(tipflow_tip_voter PUBLIC include)
target_link_libraries(tipflow_tip_voter PUBLIC opencv_core opencv_imgproc PRIVATE yaml-cpp)
target_compile_definitions(tipflow_tip_voter PRIVATE
  TIPFLOW_TIP_VOTER_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

add_executable(tipflow_tip_voter_calibrate tools/calibrate_main.cpp)
target_link_libraries(tipflow_tip_voter_calibrate PRIVATE tipflow_tip_voter Boost::program_options)

tipflow_add_test(NAME tipflow_tip_voter_tests
  SOURCES
    test/synthetic_edges.cpp
    test/test_params.cpp
    test/test_voting.cpp
    test/test_shapes.cpp
    test/test_candidates.cpp
    test/test_calibration.cpp
  LIBS tipflow_tip_voter yaml-cpp)

add_executable(tipflow_tip_voter_bench_voting bench/tip_voter_bench.cpp test/synthetic_edges.cpp)
target_include_directories(tipflow_tip_voter_bench_voting PRIVATE test)
target_link_libraries(tipflow_tip_voter_bench_voting PRIVATE tipflow_tip_voter)
set_target_properties(tipflow_tip_voter_bench_voting PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)


# Components: the voter, and the edge_motion component (kept here while the edge_motion
# package is being finished). detector_ports.hpp is shared with edge_max_detector.
add_library(tipflow_detector_ports INTERFACE)
target_include_directories(tipflow_detector_ports INTERFACE src/component)
target_link_libraries(tipflow_detector_ports INTERFACE tipflow_tip_voter Eigen3::Eigen)
tipflow_add_component(NAME tipflow_component_tip_voter
  SOURCES src/component/tip_voter_component.cpp
  LIBS tipflow_tip_voter tipflow_detector_ports)
if(TARGET tipflow_edge_motion)
  tipflow_add_component(NAME tipflow_component_edge_motion
    SOURCES src/component/edge_motion_component.cpp
    LIBS tipflow_edge_motion opencv_imgproc)
endif()

# Simulated test sequences and their scoring (tests and tipflow_perception_eval).
if(TARGET tipflow_sim_render AND TARGET tipflow_sequence_io)
  add_library(tipflow_perception_eval_support STATIC eval/perception_eval.cpp)
  target_include_directories(tipflow_perception_eval_support PUBLIC eval)
  target_link_libraries(tipflow_perception_eval_support PUBLIC tipflow_sim_render tipflow_sequence_io)
  add_executable(tipflow_perception_eval bench/perception_eval_main.cpp)
  target_link_libraries(tipflow_perception_eval PRIVATE tipflow_perception_eval_support)
  set_target_properties(tipflow_perception_eval PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()

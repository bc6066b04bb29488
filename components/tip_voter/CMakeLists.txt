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


# The voter component. detector_ports.hpp is shared with edge_max_detector.
add_library(tipflow_detector_ports INTERFACE)
target_include_directories(tipflow_detector_ports INTERFACE src/component)
target_link_libraries(tipflow_detector_ports INTERFACE tipflow_tip_voter Eigen3::Eigen)
tipflow_add_component(NAME tipflow_component_tip_voter
  SOURCES src/component/tip_voter_component.cpp
  LIBS tipflow_tip_voter tipflow_detector_ports)

# Simulated test sequences and their scoring (tests and tipflow_perception_eval).
if(TARGET tipflow_sim_render AND TARGET tipflow_sequence_io)
  add_library(tipflow_perception_eval_support STATIC eval/perception_eval.cpp)
  target_include_directories(tipflow_perception_eval_support PUBLIC eval)
  target_link_libraries(tipflow_perception_eval_support PUBLIC tipflow_sim_render tipflow_sequence_io)
  add_executable(tipflow_perception_eval bench/perception_eval_main.cpp)
  target_link_libraries(tipflow_perception_eval PRIVATE tipflow_perception_eval_support)
  set_target_properties(tipflow_perception_eval PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()

# Component and command tests: graphs of the real components, and the tipflow binary.
if(TARGET tipflow_perception_eval_support AND TARGET tipflow_component_test_probes)
  set(TIPFLOW_PERCEPTION_PROBES_DIR ${PROJECT_BINARY_DIR}/tests/plugins/perception_probes)
  add_library(tipflow_perception_test_probes MODULE test/component/probes.cpp)
  target_link_libraries(tipflow_perception_test_probes PRIVATE tipflow::framework)
  set_target_properties(tipflow_perception_test_probes PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${TIPFLOW_PERCEPTION_PROBES_DIR} CXX_VISIBILITY_PRESET hidden)
  tipflow_add_test(NAME tipflow_perception_tests
    SOURCES test/component/test_components.cpp test/component/test_cli.cpp test/component/test_accuracy.cpp
    LIBS tipflow_perception_eval_support tipflow_sequence_io tipflow::framework Eigen3::Eigen)
  target_compile_definitions(tipflow_perception_tests PRIVATE
    TIPFLOW_PERCEPTION_PROBES_DIR="${TIPFLOW_PERCEPTION_PROBES_DIR}"
    TIPFLOW_COMPONENT_PROBES_DIR="${TIPFLOW_COMPONENT_PROBES_DIR}"
    TIPFLOW_SAMPLE_DIR="${TIPFLOW_SAMPLE_SEQUENCE_DIR}")
  add_dependencies(tipflow_perception_tests tipflow_perception_test_probes tipflow_component_test_probes
    tipflow_component_camera tipflow_component_edge_motion tipflow_component_tip_voter
    tipflow_component_edge_max_detector tipflow)
endif()

if(TARGET tipflow_edge_motion AND TARGET tipflow_sim_render)
  add_executable(tipflow_tip_voter_bench_pipeline bench/pipeline_bench.cpp)
  target_link_libraries(tipflow_tip_voter_bench_pipeline PRIVATE tipflow_tip_voter tipflow_edge_motion tipflow_sim_render opencv_imgproc)
  set_target_properties(tipflow_tip_voter_bench_pipeline PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()

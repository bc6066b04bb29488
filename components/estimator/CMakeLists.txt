# tipflow_estimator: MAP 3D tool-tip estimation in the hand frame (paper §3.2, eq 1-2).
find_package(NLopt REQUIRED)
if(TARGET NLopt::nlopt_cxx)
  set(TIPFLOW_NLOPT_TARGET NLopt::nlopt_cxx)
else()
  set(TIPFLOW_NLOPT_TARGET NLopt::nlopt)
endif()

add_library(tipflow_estimator STATIC
  src/prior.cpp
  src/cost_model.cpp
  src/initialisation.cpp
  src/search.cpp
  src/validate.cpp
  src/estimator.cpp
  src/projection.cpp
  src/online.cpp
  src/tool_end.cpp
  src/rim.cpp
  src/end_profile.cpp
  src/estimate_file.cpp)
target_include_directories(tipflow_estimator PUBLIC include PRIVATE src)
target_link_libraries(tipflow_estimator PUBLIC Eigen3::Eigen opencv_core tipflow_sequence_io
                                         PRIVATE ${TIPFLOW_NLOPT_TARGET} opencv_imgproc)

tipflow_add_test(NAME tipflow_estimator_tests
  SOURCES test/synthetic.cpp test/test_estimator.cpp test/test_multi.cpp test/test_online.cpp
          test/test_prior.cpp test/test_tool_end.cpp test/test_rim.cpp test/test_end_profile.cpp
  LIBS tipflow_estimator)
target_include_directories(tipflow_estimator_tests PRIVATE src test)

add_executable(tipflow_estimator_bench_estimator bench/estimator_bench.cpp test/synthetic.cpp)
target_include_directories(tipflow_estimator_bench_estimator PRIVATE test)
target_link_libraries(tipflow_estimator_bench_estimator PRIVATE tipflow_estimator opencv_imgproc)
set_target_properties(tipflow_estimator_bench_estimator PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# Body volumes from a robot file, for the prior (eq 2); used by the component
# and by `tipflow estimate --robot-yaml`.
target_sources(tipflow_estimator PRIVATE src/robot_body.cpp)
target_link_libraries(tipflow_estimator PRIVATE yaml-cpp)

# The estimator component: detections + hand poses in, TipEstimate out.
tipflow_add_component(NAME tipflow_component_estimator
  SOURCES src/component/estimator_component.cpp
  LIBS tipflow_estimator tipflow_sequence_io)

tipflow_add_test(NAME tipflow_estimator_component_tests
  SOURCES test/component/test_estimator_component.cpp test/component/test_robot_body.cpp
  LIBS tipflow_estimator tipflow_sequence_io tipflow_component_test_support)
add_dependencies(tipflow_estimator_component_tests tipflow_component_estimator tipflow_component_test_probes)

# `tipflow estimate` end to end: runs build/bin/tipflow on sequences on disk.
tipflow_add_test(NAME tipflow_estimator_cli_tests
  SOURCES test/component/test_cli_estimate.cpp
  LIBS tipflow_sequence_io opencv_imgcodecs)
add_dependencies(tipflow_estimator_cli_tests tipflow)
target_compile_definitions(tipflow_estimator_cli_tests PRIVATE
  TIPFLOW_SAMPLE_DIR="${TIPFLOW_SAMPLE_SEQUENCE_DIR}"
  TIPFLOW_HAL_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/hal/robots")

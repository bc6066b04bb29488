# tip_voter: the multi-scale interest point detector of Kemp & Edsinger 2006, section 4.
add_library(tipflow_tip_voter STATIC
  src/params.cpp
  src/prior.cpp
  src/tip_voter.cpp
  src/scale_space_max.cpp
  src/render_planes.cpp
  src/calibration.cpp
  src/calibration_io.cpp)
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


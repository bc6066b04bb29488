add_library(tipflow_sequence_io STATIC
  src/atomic_file.cpp
  src/detections.cpp
  src/error.cpp
  src/estimate.cpp
  src/number_text.cpp
  src/png_header.cpp
  src/sequence.cpp
  src/sequence_reader.cpp
  src/sequence_writer.cpp
  src/validate.cpp
  src/yaml_fields.cpp)
target_include_directories(tipflow_sequence_io PUBLIC include PRIVATE src)
target_link_libraries(tipflow_sequence_io
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE opencv_imgcodecs yaml-cpp)

tipflow_add_test(NAME tipflow_sequence_io_tests
  SOURCES
    test/test_sample.cpp
    test/test_sequence_roundtrip.cpp
    test/test_sequence_errors.cpp
    test/test_detections.cpp
    test/test_estimate.cpp
  LIBS tipflow_sequence_io opencv_imgcodecs)

add_executable(tipflow_sequence_io_bench_read bench/bench_read.cpp)
target_link_libraries(tipflow_sequence_io_bench_read PRIVATE tipflow_sequence_io opencv_imgcodecs)
set_target_properties(tipflow_sequence_io_bench_read PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

set(TIPFLOW_SAMPLE_SEQUENCE_DIR "${PROJECT_SOURCE_DIR}/../shared/samples/brush-320x240" CACHE PATH
    "The shared sample sequence read by the sequence_io tests")
target_compile_definitions(tipflow_sequence_io_tests PRIVATE
  TIPFLOW_SAMPLE_DIR="${TIPFLOW_SAMPLE_SEQUENCE_DIR}")

# The sequence_writer component: frames + hand poses from a graph to a sequence.
tipflow_add_component(NAME tipflow_component_sequence_writer
  SOURCES src/sequence_writer_component.cpp
  LIBS tipflow_sequence_io)

tipflow_add_test(NAME tipflow_sequence_io_component_tests
  SOURCES test/component/test_sequence_writer_component.cpp
  LIBS tipflow_sequence_io tipflow_component_test_support opencv_imgcodecs)
add_dependencies(tipflow_sequence_io_component_tests
  tipflow_component_sequence_writer tipflow_component_sea_hal tipflow_component_test_probes)

# The components through the command line: `tipflow run` of a real graph
# (simulated camera -> sequence_writer) and `tipflow plugins` of each type.
tipflow_add_test(NAME tipflow_sequence_io_run_tests
  SOURCES test/component/test_run_cli.cpp
  LIBS tipflow_sequence_io opencv_imgcodecs)
add_dependencies(tipflow_sequence_io_run_tests tipflow)

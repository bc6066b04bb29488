add_library(tipflow_edge_motion STATIC
  src/edge_motion.cpp
  src/edge_detection.cpp
  src/block_matching.cpp
  src/affine_fit.cpp
  src/kinematic_gate.cpp)
target_include_directories(tipflow_edge_motion PUBLIC include PRIVATE src)
target_link_libraries(tipflow_edge_motion PUBLIC opencv_core opencv_imgproc Eigen3::Eigen)
# The SSD inner loop must be vectorised to meet the per-frame budget; -O2 of GCC 12 only does so
# with the very-cheap cost model.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/block_matching.cpp PROPERTIES COMPILE_OPTIONS "-O3")
endif()

tipflow_add_test(NAME tipflow_edge_motion_tests
  SOURCES test/test_edges.cpp test/test_block_matching.cpp test/test_affine.cpp
          test/test_gate.cpp test/test_errors.cpp test/test_brush_sample.cpp
  LIBS tipflow_edge_motion opencv_imgcodecs yaml-cpp)

add_executable(tipflow_edge_motion_bench bench/edge_motion_bench.cpp)
target_link_libraries(tipflow_edge_motion_bench PRIVATE tipflow_edge_motion)
target_include_directories(tipflow_edge_motion_bench PRIVATE test)
set_target_properties(tipflow_edge_motion_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# The edge_motion component: frames (and hand poses, for the gate) in, EdgeSet out.
tipflow_add_component(NAME tipflow_component_edge_motion
  SOURCES src/component/edge_motion_component.cpp
  LIBS tipflow_edge_motion opencv_imgproc)

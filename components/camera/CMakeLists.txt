# camera: the simulated head camera. tipflow_sim_render is the framework-free
# renderer library; its tests, benchmark and demo follow.

add_library(tipflow_sim_render STATIC
  src/background.cpp
  src/geometry.cpp
  src/hand_sweep.cpp
  src/rasterizer.cpp
  src/sensor_noise.cpp
  src/sim_renderer.cpp
  src/textures.cpp
  src/tools.cpp)
# The per-sample loops need auto-vectorisation (-O3) to fit 5 ms per frame.
set_source_files_properties(src/rasterizer.cpp src/sensor_noise.cpp PROPERTIES COMPILE_OPTIONS -O3)
target_include_directories(tipflow_sim_render PUBLIC include PRIVATE src)
target_link_libraries(tipflow_sim_render PUBLIC Eigen3::Eigen opencv_core PRIVATE opencv_imgproc opencv_videoio)

tipflow_add_test(NAME tipflow_sim_render_tests
  SOURCES test/test_tools.cpp test/test_truth.cpp test/test_render.cpp
  LIBS tipflow_sim_render opencv_imgproc)

add_executable(tipflow_sim_render_bench bench/render_bench.cpp)
target_link_libraries(tipflow_sim_render_bench PRIVATE tipflow_sim_render)
add_executable(tipflow_sim_render_demo bench/render_demo.cpp)
target_link_libraries(tipflow_sim_render_demo PRIVATE tipflow_sim_render opencv_imgcodecs)
set_target_properties(tipflow_sim_render_bench tipflow_sim_render_demo PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
include(${CMAKE_CURRENT_SOURCE_DIR}/component.cmake OPTIONAL)

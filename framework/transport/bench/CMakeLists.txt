# One-way latency of tipflow's DDS edges against raw Fast DDS (prints figures).
add_executable(tipflow_dds_bench_latency bench_latency.cpp bench_tipflow.cpp bench_raw.cpp bench_common.cpp)
target_include_directories(tipflow_dds_bench_latency PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
target_link_libraries(tipflow_dds_bench_latency PRIVATE tipflow_dds)
set_target_properties(tipflow_dds_bench_latency PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

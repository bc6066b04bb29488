# One-way latency of tipflow's DDS edges against raw Fast DDS (prints figures).
add_executable(tipflow_dds_bench_latency bench_latency.cpp bench_tipflow.cpp bench_raw.cpp bench_common.cpp)
target_include_directories(tipflow_dds_bench_latency PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
target_link_libraries(tipflow_dds_bench_latency PRIVATE tipflow_dds)
set_target_properties(tipflow_dds_bench_latency PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

# The per-message cost of counting what a reader took (seq_gaps.hpp).
add_executable(tipflow_dds_bench_seq_gaps bench_seq_gaps.cpp)
target_link_libraries(tipflow_dds_bench_seq_gaps PRIVATE tipflow_dds)
set_target_properties(tipflow_dds_bench_seq_gaps PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

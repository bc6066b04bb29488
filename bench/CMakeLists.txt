# Framework-level benchmarks; each package keeps its own under <package>/bench/.
add_executable(tipflow_bench_hop hop_bench.cpp)
target_link_libraries(tipflow_bench_hop PRIVATE tipflow_framework)
set_target_properties(tipflow_bench_hop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

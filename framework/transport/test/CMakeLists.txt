# Not tipflow_add_test: the distributed tests create network namespaces and
# run several processes, so CTest must serialise them (RESOURCE_LOCK) and
# bound them (TIMEOUT); the Catch2 discovery takes those properties here.
add_executable(tipflow_dds_tests test_config.cpp test_wire.cpp test_seq_gaps.cpp test_shm_cleanup.cpp test_distributed.cpp)
target_link_libraries(tipflow_dds_tests PRIVATE tipflow_catch_main tipflow_dds)
# test_wire.cpp checks the transport's private type support (src/type_table.hpp).
target_include_directories(tipflow_dds_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
set_target_properties(tipflow_dds_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
target_compile_definitions(tipflow_dds_tests PRIVATE
  TIPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TIPFLOW_BINARY_DIR="${PROJECT_BINARY_DIR}")
catch_discover_tests(tipflow_dds_tests TEST_PREFIX "tipflow_dds_tests:"
  PROPERTIES TIMEOUT 300 RESOURCE_LOCK tipflow_netns FAIL_REGULAR_EXPRESSION "${TIPFLOW_NO_TESTS_RAN}")
# The distributed tests run the tipflow command with the framework's test components.
add_dependencies(tipflow_dds_tests tipflow test_components)

# Interoperability: a Cyclone DDS subscriber (types from the same IDL, by
# Cyclone's idlc) reads tipflow's images. Skipped when Cyclone is absent.
find_package(CycloneDDS CONFIG QUIET)
if(CycloneDDS_FOUND)
  enable_language(C)
  idlc_generate(TARGET tipflow_cyclone_msgs FILES ${PROJECT_SOURCE_DIR}/framework/msg/tipflow_msgs.idl NO_TYPE_INFO)
  add_executable(tipflow_dds_cyclone_sub cyclone_image_sub.cpp)
  target_link_libraries(tipflow_dds_cyclone_sub PRIVATE tipflow_cyclone_msgs CycloneDDS::ddsc)
  set_target_properties(tipflow_dds_cyclone_sub PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/tipflow_msgs.c PROPERTIES COMPILE_OPTIONS "-w")
  target_compile_definitions(tipflow_dds_tests PRIVATE TIPFLOW_CYCLONE_SUB="$<TARGET_FILE:tipflow_dds_cyclone_sub>")
  add_dependencies(tipflow_dds_tests tipflow_dds_cyclone_sub)
else()
  message(STATUS "Cyclone DDS not found: the DDS interoperability test is skipped")
endif()

# The transport's own test components, a plugin the tests load with
# --plugin-path: images whose every field and byte the receiver re-checks.
add_library(dds_test_components MODULE dds_test_components.cpp)
target_link_libraries(dds_test_components PRIVATE tipflow_framework)
set_target_properties(dds_test_components PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/plugins/dds)
add_dependencies(tipflow_dds_tests dds_test_components)

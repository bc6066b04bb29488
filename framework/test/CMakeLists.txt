# Test plugins live under tests/plugins/<case>/, away from the default search
# path, so that the broken ones never disturb a real run.
set(TEST_PLUGIN_DIR ${PROJECT_BINARY_DIR}/tests/plugins)

function(tipflow_test_plugin name dir)
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE tipflow_framework)
  set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TEST_PLUGIN_DIR}/${dir})
endfunction()

tipflow_test_plugin(test_components good plugins/test_components.cpp)
tipflow_test_plugin(bad_abi abi plugins/bad_abi.cpp)
tipflow_test_plugin(bad_symbol symbol plugins/bad_symbol.cpp)
tipflow_test_plugin(dup_a dup plugins/dup.cpp)
tipflow_test_plugin(dup_b dup plugins/dup.cpp)
tipflow_test_plugin(not_a_plugin empty plugins/empty.cpp)
add_library(tipflow_test_dep SHARED plugins/dep.cpp)
set_target_properties(tipflow_test_dep PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TEST_PLUGIN_DIR}/hidden_dep)
tipflow_test_plugin(bad_dep dep plugins/bad_dep.cpp)
target_link_libraries(bad_dep PRIVATE tipflow_test_dep)
# Without a run path the loader cannot find tipflow_test_dep: a missing library.
set_target_properties(bad_dep PROPERTIES SKIP_BUILD_RPATH ON)

tipflow_add_test(NAME tipflow_framework_tests
  SOURCES test_graph_errors.cpp test_plugins.cpp test_executor.cpp test_docs.cpp test_image.cpp
  LIBS tipflow_framework)
add_dependencies(tipflow_framework_tests test_components bad_abi bad_symbol dup_a dup_b not_a_plugin bad_dep)
target_compile_definitions(tipflow_framework_tests PRIVATE TIPFLOW_TEST_PLUGIN_DIR="${TEST_PLUGIN_DIR}")

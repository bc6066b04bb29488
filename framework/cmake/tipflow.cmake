# Helper functions shared by every package of the tree.

# A CTest entry whose name Catch cannot match runs nothing and exits 0: a
# test case named with a ';' (CMake's list separator, which Catch2 v2's
# discovery does not escape) was cut there and passed without running. Such
# an entry fails instead.
set(TIPFLOW_NO_TESTS_RAN "No tests ran")

# tipflow_add_test(NAME <name> SOURCES <files...> LIBS <targets...>)
# A Catch2 v2 test executable linked with the shared test main and
# registered with CTest, one CTest entry per test case. Tests see the paths
# of the source tree, the build tree and the shared sample sequence.
function(tipflow_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE tipflow_catch_main ${T_LIBS})
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  target_compile_definitions(${T_NAME} PRIVATE
    TIPFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TIPFLOW_BINARY_DIR="${PROJECT_BINARY_DIR}"
    TIPFLOW_SAMPLE_DIR="${TIPFLOW_SAMPLE_SEQUENCE_DIR}")
  catch_discover_tests(${T_NAME} TEST_PREFIX "${T_NAME}:" PROPERTIES TIMEOUT 600
    FAIL_REGULAR_EXPRESSION "${TIPFLOW_NO_TESTS_RAN}")
endfunction()

# tipflow_add_component(NAME <type-library> SOURCES <files...> LIBS <targets...>)
# A component (or plugin) shared library that the runtime loads by type name.
# It lands in lib/tipflow/, the directory the runtime searches first.
function(tipflow_add_component)
  cmake_parse_arguments(C "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_library(${C_NAME} MODULE ${C_SOURCES})
  target_link_libraries(${C_NAME} PRIVATE tipflow::framework ${C_LIBS})
  set_target_properties(${C_NAME} PROPERTIES
    PREFIX "lib"
    LIBRARY_OUTPUT_DIRECTORY ${TIPFLOW_PLUGIN_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  install(TARGETS ${C_NAME} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/tipflow)
  if(TARGET tipflow_plugins_all)
    add_dependencies(tipflow_plugins_all ${C_NAME})
  endif()
endfunction()

# The tipflow command: each cmd_*.cpp file registers one subcommand.
file(GLOB TIPFLOW_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(tipflow main.cpp options.cpp crash_report.cpp ${TIPFLOW_CLI_COMMANDS})
target_link_libraries(tipflow PRIVATE tipflow_framework Boost::program_options)
# The offline commands call the framework-free libraries directly.
foreach(lib tipflow_sequence_io tipflow_estimator tipflow_tip_voter tipflow_edge_motion tipflow_edge_max tipflow_hal tipflow_behaviour)
  if(TARGET ${lib})
    target_link_libraries(tipflow PRIVATE ${lib})
  endif()
endforeach()
set_target_properties(tipflow PROPERTIES BUILD_RPATH "$ORIGIN/../lib" INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
add_dependencies(tipflow tipflow_plugins_all)
install(TARGETS tipflow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

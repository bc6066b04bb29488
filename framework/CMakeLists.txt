# The tipflow framework: message types, component API, plugin registry,
# graph loader, executor, and the `tipflow` command-line tool.

find_program(FASTDDSGEN fastddsgen REQUIRED)

# One definition of every message: fastddsgen generates the C++ classes used
# in-process and the DDS type support from framework/msg/tipflow_msgs.idl.
set(TIPFLOW_MSG_IDL ${CMAKE_CURRENT_SOURCE_DIR}/msg/tipflow_msgs.idl)
set(TIPFLOW_MSG_GEN ${CMAKE_CURRENT_BINARY_DIR}/msg_gen)
add_custom_command(
  OUTPUT ${TIPFLOW_MSG_GEN}/tipflow_msgs.h ${TIPFLOW_MSG_GEN}/tipflow_msgs.cxx
         ${TIPFLOW_MSG_GEN}/tipflow_msgsPubSubTypes.h ${TIPFLOW_MSG_GEN}/tipflow_msgsPubSubTypes.cxx
  COMMAND ${CMAKE_COMMAND} -E make_directory ${TIPFLOW_MSG_GEN}
  COMMAND ${FASTDDSGEN} -replace -d ${TIPFLOW_MSG_GEN} ${TIPFLOW_MSG_IDL} > ${TIPFLOW_MSG_GEN}/fastddsgen.log
  DEPENDS ${TIPFLOW_MSG_IDL}
  COMMENT "Generating message types from tipflow_msgs.idl")
add_custom_target(tipflow_msgs_generated DEPENDS ${TIPFLOW_MSG_GEN}/tipflow_msgs.h)

add_library(tipflow_framework SHARED
  ${TIPFLOW_MSG_GEN}/tipflow_msgs.cxx
  src/spec.cpp
  src/image.cpp
  src/registry.cpp
  src/graph_parse.cpp
  src/graph_resolve.cpp
  src/executor.cpp)
add_library(tipflow::framework ALIAS tipflow_framework)
add_dependencies(tipflow_framework tipflow_msgs_generated)
target_include_directories(tipflow_framework PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${TIPFLOW_MSG_GEN}>)
target_link_libraries(tipflow_framework PUBLIC fastcdr yaml-cpp opencv_core Eigen3::Eigen Threads::Threads PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(tipflow_framework PRIVATE
  TIPFLOW_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/tipflow")
# Generated code is not ours to warn about.
set_source_files_properties(${TIPFLOW_MSG_GEN}/tipflow_msgs.cxx PROPERTIES COMPILE_OPTIONS "-w")
install(TARGETS tipflow_framework LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The DDS type support of the same messages, for the transport.
add_library(tipflow_msgs_dds SHARED ${TIPFLOW_MSG_GEN}/tipflow_msgsPubSubTypes.cxx)
set_source_files_properties(${TIPFLOW_MSG_GEN}/tipflow_msgsPubSubTypes.cxx PROPERTIES COMPILE_OPTIONS "-w")
target_link_libraries(tipflow_msgs_dds PUBLIC tipflow_framework fastrtps)
install(TARGETS tipflow_msgs_dds LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

add_custom_target(tipflow_plugins_all)

add_subdirectory(transport)

add_subdirectory(test)

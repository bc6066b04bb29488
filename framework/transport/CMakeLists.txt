# DDS transport: the edges of a graph that cross processes (and hosts) become
# Fast DDS topics; `tipflow run` launches and supervises the processes.

# The transport's control topic type, generated like the pipeline's messages.
set(TIPFLOW_CTL_IDL ${CMAKE_CURRENT_SOURCE_DIR}/msg/tipflow_control.idl)
set(TIPFLOW_CTL_GEN ${CMAKE_CURRENT_BINARY_DIR}/ctl_gen)
add_custom_command(
  OUTPUT ${TIPFLOW_CTL_GEN}/tipflow_control.cxx ${TIPFLOW_CTL_GEN}/tipflow_controlPubSubTypes.cxx
  COMMAND ${CMAKE_COMMAND} -E make_directory ${TIPFLOW_CTL_GEN}
  COMMAND ${FASTDDSGEN} -replace -d ${TIPFLOW_CTL_GEN} ${TIPFLOW_CTL_IDL} > ${TIPFLOW_CTL_GEN}/fastddsgen.log
  DEPENDS ${TIPFLOW_CTL_IDL}
  COMMENT "Generating the transport's control type")
set_source_files_properties(${TIPFLOW_CTL_GEN}/tipflow_control.cxx ${TIPFLOW_CTL_GEN}/tipflow_controlPubSubTypes.cxx
  PROPERTIES COMPILE_OPTIONS "-w")

add_library(tipflow_dds STATIC
  ${TIPFLOW_CTL_GEN}/tipflow_control.cxx
  ${TIPFLOW_CTL_GEN}/tipflow_controlPubSubTypes.cxx
  src/transport_config.cpp
  src/participant.cpp
  src/type_table.cpp
  src/dds_bridge.cpp
  src/supervisor.cpp)
target_include_directories(tipflow_dds PUBLIC include PRIVATE src ${TIPFLOW_CTL_GEN})
target_link_libraries(tipflow_dds PUBLIC tipflow_framework tipflow_msgs_dds fastrtps fastcdr)

# The CLI target is defined after this folder; link it to the transport once
# the top-level directory is processed.
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL target_link_libraries tipflow PRIVATE tipflow_dds)

add_subdirectory(test)
add_subdirectory(bench)

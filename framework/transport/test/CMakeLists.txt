tipflow_add_test(NAME tipflow_dds_tests
  SOURCES test_config.cpp test_distributed.cpp
  LIBS tipflow_dds)
# The distributed tests run the tipflow command with the framework's test components.
add_dependencies(tipflow_dds_tests tipflow test_components)

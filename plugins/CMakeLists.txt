# Swappable alternatives to the built-in components.
add_subdirectory(edge_max_detector)

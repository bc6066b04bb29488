# One folder per component package: a framework-free library of the paper's
# algorithm plus the thin component that binds it to ports and parameters.
add_subdirectory(sequence_io)
add_subdirectory(camera)
add_subdirectory(edge_motion)
add_subdirectory(tip_voter)
add_subdirectory(estimator)
add_subdirectory(controller)
add_subdirectory(behaviour)

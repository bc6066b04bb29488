# edge_motion: the package's targets are defined here

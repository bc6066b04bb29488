# camera: the package's targets are defined here

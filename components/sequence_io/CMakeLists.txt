# sequence_io: the package's targets are defined here

# tip_voter: the package's targets are defined here

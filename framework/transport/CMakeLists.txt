# DDS transport: targets defined here

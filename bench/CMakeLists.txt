# subdirectories are added as packages land

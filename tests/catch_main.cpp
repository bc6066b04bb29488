// The one Catch2 v2 main shared by every test executable of the tree.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

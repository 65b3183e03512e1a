// The one Catch2 main, compiled once so each test file stays cheap to rebuild.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary for the whole suite (links once on a 2-core machine); tests live in one folder per stage.
file(GLOB_RECURSE PERENNIAL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(perennial_tests ${PERENNIAL_TEST_SOURCES})
target_link_libraries(perennial_tests PRIVATE perennial perennial_flags GTest::gtest GTest::gtest_main yaml-cpp)
target_compile_definitions(perennial_tests PRIVATE
  PERENNIAL_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  PERENNIAL_CLI_PATH="$<TARGET_FILE:perennial_cli>"
  PERENNIAL_PG_SERVER_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/pg/pg_test_server.sh")
add_dependencies(perennial_tests perennial_cli)
# The test code itself is compiled at -O1 in release (the library and the CLI it drives stay at -O3): the
# test units are GoogleTest-heavy and -O3 costs ~20 % more compile time for no run time that matters.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  target_compile_options(perennial_tests PRIVATE -O1)
endif()
# The headers every test unit parses, compiled once (measured on 4 units: 1.3-1.6 s of 2-6.6 s saved per
# unit, about a third; the header itself costs 9 s once).
target_precompile_headers(perennial_tests PRIVATE
  <gtest/gtest.h> <Eigen/Core> <fmt/format.h> <yaml-cpp/yaml.h>
  <algorithm> <cmath> <filesystem> <fstream> <functional> <map> <memory> <optional> <random> <sstream>
  <string> <vector>)
# One PostgreSQL server for the whole run (tests/pg/pg_test_server.sh in a temporary folder, stopped at the
# end): the database-map tests use it; a test binary run alone starts its own.
set(PERENNIAL_PG_STATE ${CMAKE_CURRENT_BINARY_DIR}/pg_test_server.state)
add_test(NAME PgTestServerStart COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pg/pg_test_server.sh start ${PERENNIAL_PG_STATE})
add_test(NAME PgTestServerStop COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pg/pg_test_server.sh stop ${PERENNIAL_PG_STATE})
set_tests_properties(PgTestServerStart PROPERTIES FIXTURES_SETUP pg_server TIMEOUT 120)
set_tests_properties(PgTestServerStop PROPERTIES FIXTURES_CLEANUP pg_server TIMEOUT 120)
gtest_discover_tests(perennial_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
                     FIXTURES_REQUIRED pg_server ENVIRONMENT PERENNIAL_TEST_PG_STATE=${PERENNIAL_PG_STATE})

# The installed tree, used from a separate CMake project (install_test.sh). Not under the sanitizers: the
# installed static libraries would need their runtime in the consumer's link.
if(NOT PERENNIAL_SANITIZE)
  add_dependencies(perennial_tests perennial_shared)  # installed with the rest: built by the test command
  add_test(NAME InstallAndConsume
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(InstallAndConsume PROPERTIES TIMEOUT 300 LABELS install)
endif()

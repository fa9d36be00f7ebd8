find_package(benchmark REQUIRED)

# One benchmark binary per stage; each prints a Google Benchmark table. localization_bench is a whole
# drive (seconds, not microseconds, per run) and recording_bench reads a whole recording: plain programs that
# print their own table.
file(GLOB PERENNIAL_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${PERENNIAL_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  if(name STREQUAL "localization_bench" OR name STREQUAL "recording_bench" OR
     name STREQUAL "carmen_bench" OR name STREQUAL "fleet_bench")
    target_link_libraries(${name} PRIVATE perennial perennial_flags)
  else()
    target_link_libraries(${name} PRIVATE perennial perennial_flags benchmark::benchmark benchmark::benchmark_main)
  endif()
endforeach()
# The fleet benchmark drives `perennial` processes and starts its own PostgreSQL server.
target_link_libraries(fleet_bench PRIVATE yaml-cpp)
target_compile_definitions(fleet_bench PRIVATE PERENNIAL_CLI_PATH="$<TARGET_FILE:perennial_cli>"
  PERENNIAL_PG_SERVER_SCRIPT="${PROJECT_SOURCE_DIR}/tests/pg/pg_test_server.sh")
add_dependencies(fleet_bench perennial_cli)

find_package(benchmark REQUIRED)

# One benchmark binary per stage; each prints a Google Benchmark table. localization_bench is a whole
# drive (seconds, not microseconds, per run) and recording_bench reads a whole recording: plain programs that
# print their own table.
file(GLOB PERENNIAL_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${PERENNIAL_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  if(name STREQUAL "localization_bench" OR name STREQUAL "recording_bench" OR
     name STREQUAL "carmen_bench")
    target_link_libraries(${name} PRIVATE perennial perennial_flags)
  else()
    target_link_libraries(${name} PRIVATE perennial perennial_flags benchmark::benchmark benchmark::benchmark_main)
  endif()
endforeach()

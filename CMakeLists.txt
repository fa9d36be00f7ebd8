cmake_minimum_required(VERSION 3.25)
project(perennial VERSION 0.1.0 LANGUAGES CXX)

# Long-term map-based LiDAR localization (LS2N parking-lot paper): library, CLI, tests, benchmarks.
option(PERENNIAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PERENNIAL_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(PERENNIAL_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(PERENNIAL_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GeographicLib REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)  # stationarity tiles are zlib-compressed (zlib1g-dev, with libpng-dev)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)

# Warnings and sanitizers are per target, through this interface library.
add_library(perennial_flags INTERFACE)
target_compile_options(perennial_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                 -Wno-sign-conversion -Wnon-virtual-dtor)
if(PERENNIAL_SANITIZE)
  target_compile_options(perennial_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(perennial_flags INTERFACE -fsanitize=address,undefined)
endif()
if(PERENNIAL_NATIVE)
  target_compile_options(perennial_flags INTERFACE -march=native)
endif()

# The library: one folder per stage of the data flow (core, sensor, map, matching, filter, mapping,
# localization, simulation, evaluation). Files are collected per folder so each stage stays self-contained.
file(GLOB_RECURSE PERENNIAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/perennial/*.cpp)
add_library(perennial STATIC ${PERENNIAL_SOURCES})
add_library(perennial::perennial ALIAS perennial)
target_include_directories(perennial PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(perennial
  PUBLIC Eigen3::Eigen fmt::fmt spdlog::spdlog Threads::Threads
  PRIVATE perennial_flags yaml-cpp PNG::PNG ZLIB::ZLIB PkgConfig::PCAP nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES})
target_include_directories(perennial PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_compile_definitions(perennial PUBLIC PERENNIAL_VERSION="${PROJECT_VERSION}"
                                   PRIVATE PERENNIAL_SHARE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/share/perennial")

# The thin CLI: each subcommand in its own file, registered at start-up.
file(GLOB PERENNIAL_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/perennial/*.cpp)
add_executable(perennial_cli ${PERENNIAL_CLI_SOURCES})
set_target_properties(perennial_cli PROPERTIES OUTPUT_NAME perennial)
target_link_libraries(perennial_cli PRIVATE perennial perennial_flags CLI11::CLI11 yaml-cpp)

if(PERENNIAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PERENNIAL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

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
# Recordings: rosbag2 sqlite3 storage, MCAP chunks (lz4, zstd).
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
# ROS 1 bags are read with Debian's librosbag-storage-dev (no ROS master needed). Its headers pull in
# pluginlib, class_loader, rcpputils, rcutils and ament_index_cpp, each in its own include folder.
find_path(ROSBAG_STORAGE_INCLUDE_DIR rosbag/bag.h REQUIRED)
set(ROSBAG_STORAGE_INCLUDE_DIRS)
if(NOT ROSBAG_STORAGE_INCLUDE_DIR STREQUAL "/usr/include")  # never -isystem the system folder itself
  list(APPEND ROSBAG_STORAGE_INCLUDE_DIRS ${ROSBAG_STORAGE_INCLUDE_DIR})
endif()
foreach(sub pluginlib class_loader rcpputils rcutils ament_index_cpp)
  find_path(ROSBAG_${sub}_DIR NAMES ${sub} PATHS /usr/include/${sub} NO_DEFAULT_PATH REQUIRED)
  list(APPEND ROSBAG_STORAGE_INCLUDE_DIRS ${ROSBAG_${sub}_DIR})
endforeach()
set(ROSBAG_STORAGE_LIBRARIES)
foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge class_loader boost_filesystem)
  find_library(ROSBAG_LIB_${lib} ${lib} REQUIRED)
  list(APPEND ROSBAG_STORAGE_LIBRARIES ${ROSBAG_LIB_${lib}})
endforeach()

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
# The commit the library was built from (the report names it), regenerated at every build.
set(PERENNIAL_GIT_REVISION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/git_revision.cpp)
add_custom_target(perennial_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${PERENNIAL_GIT_REVISION_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${PERENNIAL_GIT_REVISION_CPP}
  COMMENT "" VERBATIM)
add_library(perennial STATIC ${PERENNIAL_SOURCES} ${PERENNIAL_GIT_REVISION_CPP})
add_dependencies(perennial perennial_git_revision)
add_library(perennial::perennial ALIAS perennial)
target_include_directories(perennial PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(perennial
  PUBLIC Eigen3::Eigen fmt::fmt spdlog::spdlog Threads::Threads
  PRIVATE perennial_flags yaml-cpp PNG::PNG ZLIB::ZLIB PkgConfig::PCAP nlohmann_json::nlohmann_json ${GeographicLib_LIBRARIES}
          PkgConfig::SQLITE3 PkgConfig::LZ4 PkgConfig::ZSTD ${ROSBAG_STORAGE_LIBRARIES})
target_include_directories(perennial PRIVATE ${GeographicLib_INCLUDE_DIRS})
# Only the ROS 1 bag reader sees the rosbag headers (system includes: their warnings are not ours).
list(TRANSFORM ROSBAG_STORAGE_INCLUDE_DIRS PREPEND "-isystem" OUTPUT_VARIABLE ROSBAG_ISYSTEM)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/perennial/sensor/recording/ros1_bag_reader.cpp
  PROPERTIES COMPILE_OPTIONS "${ROSBAG_ISYSTEM}")
target_compile_definitions(perennial PUBLIC PERENNIAL_VERSION="${PROJECT_VERSION}"
                                   PRIVATE PERENNIAL_SHARE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/share/perennial")

# The thin CLI: each subcommand in its own file, registered at start-up.
file(GLOB PERENNIAL_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/perennial/*.cpp)
add_executable(perennial_cli ${PERENNIAL_CLI_SOURCES})
# The CLI's units each include CLI11 (header-only, ~6 s of compile a unit): compiled as a few unity units.
set_target_properties(perennial_cli PROPERTIES OUTPUT_NAME perennial UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
target_link_libraries(perennial_cli PRIVATE perennial perennial_flags CLI11::CLI11 yaml-cpp)

if(PERENNIAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PERENNIAL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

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

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/perennial_dependencies.cmake)  # what the library links (shared with perennialConfig.cmake)
find_package(CLI11 REQUIRED)                   # the CLI only
# The ROS 1 bag reader's headers: pluginlib, class_loader, rcpputils, rcutils and ament_index_cpp, each in
# its own include folder (needed to build only, not by a user of the installed library).
find_path(ROSBAG_STORAGE_INCLUDE_DIR rosbag/bag.h REQUIRED)
set(ROSBAG_STORAGE_INCLUDE_DIRS)
if(NOT ROSBAG_STORAGE_INCLUDE_DIR STREQUAL "/usr/include")  # never -isystem the system folder itself
  list(APPEND ROSBAG_STORAGE_INCLUDE_DIRS ${ROSBAG_STORAGE_INCLUDE_DIR})
endif()
foreach(sub pluginlib class_loader rcpputils rcutils ament_index_cpp)
  find_path(ROSBAG_${sub}_DIR NAMES ${sub} PATHS /usr/include/${sub} NO_DEFAULT_PATH REQUIRED)
  list(APPEND ROSBAG_STORAGE_INCLUDE_DIRS ${ROSBAG_${sub}_DIR})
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

# The library in layers, one static library each (and all of them as one shared library), so a user of
# the matcher links perennial::core only, not the recordings' readers, the simulator or the report:
#   core        types, georeference, files, the tiled map, matching, the Kalman filter
#   sensor      VLP-16 pcap, day folders, ROS 1 / ROS 2 bags and MCAP, occupancy vectors
#   pipelines   evaluation, map building, localization
#   simulation  the simulated world and its sensors
#   experiment  the paper's experiment and its report
# Each layer's objects are compiled once, position-independent (without semantic interposition, so calls
# inside the library inline as in a static build), and go into both.
set(PERENNIAL_GIT_REVISION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/git_revision.cpp)
add_custom_target(perennial_git_revision  # the commit the library was built from (the report names it)
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${PERENNIAL_GIT_REVISION_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${PERENNIAL_GIT_REVISION_CPP}
  COMMENT "" VERBATIM)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/perennial/core/version.cpp
  PROPERTIES COMPILE_DEFINITIONS PERENNIAL_VERSION="${PROJECT_VERSION}")
# Only the ROS 1 bag reader sees the rosbag headers (system includes: their warnings are not ours).
list(TRANSFORM ROSBAG_STORAGE_INCLUDE_DIRS PREPEND "-isystem" OUTPUT_VARIABLE ROSBAG_ISYSTEM)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/perennial/sensor/recording/ros1_bag_reader.cpp
  PROPERTIES COMPILE_OPTIONS "${ROSBAG_ISYSTEM}")

set(PERENNIAL_LAYERS)
set(PERENNIAL_PRIVATE_DEPS)
# perennial_layer(NAME DIRS dir... [EXTRA file...] PUBLIC dep... PRIVATE dep...)
function(perennial_layer name)
  cmake_parse_arguments(L "" "" "DIRS;EXTRA;PUBLIC;PRIVATE" ${ARGN})
  set(sources)
  foreach(dir ${L_DIRS})
    file(GLOB_RECURSE found CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/perennial/${dir}/*.cpp)
    list(APPEND sources ${found})
  endforeach()
  set(objects perennial_${name}_objects)
  add_library(${objects} OBJECT ${sources} ${L_EXTRA})
  set_target_properties(${objects} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${objects} PRIVATE -fno-semantic-interposition)
  target_link_libraries(${objects} PUBLIC ${L_PUBLIC} PRIVATE perennial_flags ${L_PRIVATE})
  target_include_directories(${objects} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>)
  add_library(perennial_${name} STATIC $<TARGET_OBJECTS:${objects}>)
  add_library(perennial::${name} ALIAS perennial_${name})
  set_target_properties(perennial_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(perennial_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(perennial_${name} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
  set(PERENNIAL_LAYERS ${PERENNIAL_LAYERS} ${name} PARENT_SCOPE)
  set(PERENNIAL_PRIVATE_DEPS ${PERENNIAL_PRIVATE_DEPS} ${L_PRIVATE} PARENT_SCOPE)
endfunction()

perennial_layer(core DIRS core io map matching filter EXTRA ${PERENNIAL_GIT_REVISION_CPP}
  PUBLIC Eigen3::Eigen fmt::fmt Threads::Threads
  PRIVATE spdlog::spdlog yaml-cpp PNG::PNG ZLIB::ZLIB nlohmann_json::nlohmann_json perennial_deps::GeographicLib
          PkgConfig::LIBPQ)
add_dependencies(perennial_core_objects perennial_git_revision)
perennial_layer(sensor DIRS sensor
  PUBLIC perennial_core
  PRIVATE spdlog::spdlog yaml-cpp ZLIB::ZLIB PkgConfig::PCAP PkgConfig::SQLITE3 PkgConfig::LZ4 PkgConfig::ZSTD
          perennial_deps::rosbag_storage)
perennial_layer(pipelines DIRS evaluation mapping localization
  PUBLIC perennial_sensor
  PRIVATE spdlog::spdlog yaml-cpp ZLIB::ZLIB)
perennial_layer(simulation DIRS simulation
  PUBLIC perennial_sensor
  PRIVATE yaml-cpp)
perennial_layer(experiment DIRS experiment
  PUBLIC perennial_pipelines perennial_simulation
  PRIVATE yaml-cpp)
list(REMOVE_DUPLICATES PERENNIAL_PRIVATE_DEPS)

# All the layers: what the CLI, the tests and the benchmarks link.
add_library(perennial INTERFACE)
add_library(perennial::perennial ALIAS perennial)
target_link_libraries(perennial INTERFACE perennial_experiment)

# The same objects as one shared library (libperennial.so), for programs that load it.
set(PERENNIAL_ALL_OBJECTS)
foreach(layer ${PERENNIAL_LAYERS})
  list(APPEND PERENNIAL_ALL_OBJECTS $<TARGET_OBJECTS:perennial_${layer}_objects>)
endforeach()
add_library(perennial_shared SHARED ${PERENNIAL_ALL_OBJECTS})
add_library(perennial::shared ALIAS perennial_shared)
set_target_properties(perennial_shared PROPERTIES OUTPUT_NAME perennial EXPORT_NAME shared
                                                  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(perennial_shared PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(perennial_shared PUBLIC Eigen3::Eigen fmt::fmt Threads::Threads
                                       PRIVATE perennial_flags ${PERENNIAL_PRIVATE_DEPS})

# The thin CLI: each subcommand in its own file, registered at start-up.
file(GLOB PERENNIAL_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/perennial/*.cpp)
add_executable(perennial_cli ${PERENNIAL_CLI_SOURCES})
# The CLI's units each include CLI11 (header-only, ~6 s of compile a unit): compiled as a few unity units.
set_target_properties(perennial_cli PROPERTIES OUTPUT_NAME perennial UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
target_link_libraries(perennial_cli PRIVATE perennial perennial_flags CLI11::CLI11 yaml-cpp spdlog::spdlog)

# Install: headers, the layer libraries and the shared one, the CLI, share/perennial, and the package
# config (find_package(perennial) then perennial::core, ..., perennial::perennial, perennial::shared).
install(DIRECTORY src/perennial DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
set(PERENNIAL_INSTALLED_LIBRARIES)
foreach(layer ${PERENNIAL_LAYERS})
  list(APPEND PERENNIAL_INSTALLED_LIBRARIES perennial_${layer})
endforeach()
install(TARGETS ${PERENNIAL_INSTALLED_LIBRARIES} perennial perennial_shared EXPORT perennialTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS perennial_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY share/perennial DESTINATION ${CMAKE_INSTALL_DATADIR})
set(PERENNIAL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/perennial)
install(EXPORT perennialTargets NAMESPACE perennial:: DESTINATION ${PERENNIAL_CMAKE_DIR})
configure_package_config_file(cmake/perennialConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/perennialConfig.cmake
                              INSTALL_DESTINATION ${PERENNIAL_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/perennialConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/perennialConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/perennialConfigVersion.cmake
              cmake/perennial_dependencies.cmake DESTINATION ${PERENNIAL_CMAKE_DIR})

if(PERENNIAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PERENNIAL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

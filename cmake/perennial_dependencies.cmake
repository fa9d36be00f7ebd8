# The libraries perennial links, found the same way when perennial is built and when an installed
# perennial is used (perennialConfig.cmake includes this file): every package comes from Debian 12.
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(fmt)
find_dependency(spdlog)
find_dependency(yaml-cpp)
find_dependency(PNG)
find_dependency(ZLIB)
find_dependency(nlohmann_json 3)
find_dependency(Threads)
find_dependency(PkgConfig)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)  # rosbag2 sqlite3 storage
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)       # MCAP chunks
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)      # maps kept in PostgreSQL (libpq-dev)
# Debian ships GeographicLib with a find module only: an imported target made from what it finds.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_dependency(GeographicLib)
if(NOT TARGET perennial_deps::GeographicLib)
  add_library(perennial_deps::GeographicLib UNKNOWN IMPORTED)
  set_target_properties(perennial_deps::GeographicLib PROPERTIES
    IMPORTED_LOCATION "${GeographicLib_LIBRARIES}" INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIRS}")
endif()
# ROS 1 bags are read with Debian's librosbag-storage-dev (no ROS master needed): its libraries as one target.
if(NOT TARGET perennial_deps::rosbag_storage)
  add_library(perennial_deps::rosbag_storage INTERFACE IMPORTED)
  foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge class_loader boost_filesystem)
    find_library(PERENNIAL_ROSBAG_LIB_${lib} ${lib} REQUIRED)
    target_link_libraries(perennial_deps::rosbag_storage INTERFACE ${PERENNIAL_ROSBAG_LIB_${lib}})
  endforeach()
endif()

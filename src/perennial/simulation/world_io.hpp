#pragma once
// The world file (format documented in docs/world-format.md) and the GeoJSON of the fixed structures.
#include <filesystem>

#include "perennial/simulation/world.hpp"

namespace perennial::simulation {

/// Reads a world YAML file; throws perennial::InputError naming the file and line of a bad entry.
World read_world_yaml(const std::filesystem::path& file);
/// Writes the world in the same format (every space and shape spelled out), so a user can start from it.
void write_world_yaml(const World& world, const std::filesystem::path& file);
/// Fixed-structure footprints (0.5-1.7 m band) in WGS84: boxes as Polygons, cylinders as Points with a
/// "radius_m" property; properties id, kind, fixed, z_max_m.
void write_fixed_structures_geojson(const World& world, const std::filesystem::path& file);

}  // namespace perennial::simulation

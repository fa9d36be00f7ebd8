#pragma once
// map.yaml: what a map folder is (georeference, tile geometry, value conventions). Written so that a
// person, a GIS and ROS users can read it; the tiles' PNG encoding follows ROS map_server (negate: 0).
#include <filesystem>
#include <string>

#include "perennial/core/georeference.hpp"
#include "perennial/map/tile_grid.hpp"

namespace perennial::map {

struct MapMetadata {
  Georeference georeference;  ///< origin of the local ENU frame the tiles live in
  TileGridOptions grid;       ///< tile size and resolution
};

/// Writes MAP/map.yaml atomically.
void write_map_metadata(const std::filesystem::path& file, const MapMetadata& metadata);
/// Reads MAP/map.yaml; the origin may be given as latitude/longitude/altitude or as a UTM zone with
/// easting/northing. Throws InputError naming the file and the field on anything missing or wrong.
MapMetadata read_map_metadata(const std::filesystem::path& file);
/// map.yaml's text (a database map keeps it as it is in a folder).
[[nodiscard]] std::string map_metadata_yaml(const MapMetadata& metadata);
/// Parses map.yaml's text; `file` names it in the errors (a file, or a database map's URI).
[[nodiscard]] MapMetadata parse_map_metadata(const std::string& text, const std::filesystem::path& file);

}  // namespace perennial::map

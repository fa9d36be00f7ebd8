#include "perennial/map/map_metadata.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "perennial/core/error.hpp"
#include "perennial/io/atomic_file.hpp"
#include "perennial/io/regular_file.hpp"

namespace perennial::map {

std::string map_metadata_yaml(const MapMetadata& m) {
  const GeoPoint& o = m.georeference.origin();
  const auto utm = m.georeference.origin_utm();
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "perennial-tiled-map";
  out << YAML::Key << "version" << YAML::Value << 1;
  out << YAML::Key << "georeference" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "frame" << YAML::Value << "ENU";
  out << YAML::Comment("x east, y north, z up [m], tangent plane at the origin (WGS84)");
  out << YAML::Key << "origin" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "latitude_deg" << YAML::Value << o.latitude_deg;
  out << YAML::Key << "longitude_deg" << YAML::Value << o.longitude_deg;
  out << YAML::Key << "altitude_m" << YAML::Value << o.altitude_m;
  out << YAML::EndMap;
  out << YAML::Key << "origin_utm" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "zone" << YAML::Value << utm.zone;
  out << YAML::Key << "hemisphere" << YAML::Value << (utm.northern ? "north" : "south");
  out << YAML::Key << "easting_m" << YAML::Value << utm.easting;
  out << YAML::Key << "northing_m" << YAML::Value << utm.northing;
  out << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "tile_size_m" << YAML::Value << m.grid.tile_size_m;
  out << YAML::Key << "resolution_m" << YAML::Value << m.grid.resolution_m;
  out << YAML::Key << "cells_per_side" << YAML::Value << m.grid.cells_per_side();
  out << YAML::Key << "tiles" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "occupancy" << YAML::Value << "tiles/tile_<ix>_<iy>.png";
  out << YAML::Key << "mask" << YAML::Value << "mask/mask_<ix>_<iy>.png";
  out << YAML::Key << "coverage" << YAML::Value
      << "tile (ix, iy) covers [ix, ix+1) * tile_size_m east and [iy, iy+1) * tile_size_m north; "
         "image row 0 is its north edge";
  out << YAML::EndMap;
  out << YAML::Key << "values" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "occupancy" << YAML::Value << "0 free .. 100 occupied, 50 never observed";
  out << YAML::Key << "png" << YAML::Value
      << "pixel = 255 - round(2.55 * value): free white, occupied black, unknown grey";
  out << YAML::Key << "mask_png" << YAML::Value << "0 (black) = fixed structure, 255 (white) = not fixed";
  out << YAML::Key << "ros_map_server" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "negate"
      << YAML::Value << 0 << YAML::Key << "occupied_thresh" << YAML::Value << 0.65 << YAML::Key
      << "free_thresh" << YAML::Value << 0.196 << YAML::EndMap;
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str(), out.size());
}

void write_map_metadata(const std::filesystem::path& file, const MapMetadata& m) {
  io::write_file_atomically(file, map_metadata_yaml(m));
}

namespace {

template <typename T>
T required(const YAML::Node& node, const char* key, const std::filesystem::path& file) {
  const YAML::Node v = node[key];
  if (!v) throw InputError(fmt::format("{}: missing field '{}'", file.string(), key));
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(fmt::format("{}: field '{}' has a wrong type", file.string(), key));
  }
}

/// node[key] must be a map: yaml-cpp's operator[] throws YAML::BadSubscript on a scalar or a sequence
/// (found by fuzzing).
YAML::Node section(const YAML::Node& node, const char* key, const std::filesystem::path& file) {
  const YAML::Node v = node[key];
  if (!v) throw InputError(fmt::format("{}: missing field '{}'", file.string(), key));
  if (!v.IsMap())
    throw InputError(fmt::format("{}:{}: field '{}' is not a map", file.string(), v.Mark().line + 1, key));
  return v;
}

double finite(double v, const char* key, const std::filesystem::path& file, double limit) {
  if (!(std::abs(v) <= limit))
    throw InputError(
        fmt::format("{}: field '{}' is {}, not in [-{}, {}]", file.string(), key, v, limit, limit));
  return v;
}

}  // namespace

MapMetadata read_map_metadata(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file))
    throw InputError(fmt::format("{}: no such map manifest", file.string()));
  io::require_regular_file(file, "map manifest");
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) throw InputError(fmt::format("{}: cannot read", file.string()));
  return parse_map_metadata(text, file);
}

MapMetadata parse_map_metadata(const std::string& text, const std::filesystem::path& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: not valid YAML ({})", file.string(), e.what()));
  }
  if (!root.IsMap()) throw InputError(fmt::format("{}: not a map manifest", file.string()));
  MapMetadata m;
  m.grid.tile_size_m = required<double>(root, "tile_size_m", file);
  m.grid.resolution_m = required<double>(root, "resolution_m", file);
  try {
    m.grid.validate();
  } catch (const OptionsError& e) {
    throw InputError(fmt::format("{}: {}", file.string(), e.what()));
  }
  const YAML::Node geo = section(root, "georeference", file);
  // An origin off the globe would give NaN positions far from the cause; GeographicLib throws its own
  // exception for a UTM zone or coordinates out of range.
  constexpr double kMaxAltitude_m = 1e5;
  if (geo["origin"]) {
    const YAML::Node o = section(geo, "origin", file);
    m.georeference = Georeference(GeoPoint{
        finite(required<double>(o, "latitude_deg", file), "latitude_deg", file, 90.0),
        finite(required<double>(o, "longitude_deg", file), "longitude_deg", file, 180.0),
        o["altitude_m"] ? finite(required<double>(o, "altitude_m", file), "altitude_m", file, kMaxAltitude_m)
                        : 0.0});
  } else if (geo["origin_utm"]) {
    const YAML::Node u = section(geo, "origin_utm", file);
    Georeference::Utm utm;
    utm.zone = required<int>(u, "zone", file);
    utm.northern = required<std::string>(u, "hemisphere", file) != "south";
    utm.easting = finite(required<double>(u, "easting_m", file), "easting_m", file, 1e7);
    utm.northing = finite(required<double>(u, "northing_m", file), "northing_m", file, 1e7);
    const double altitude =
        u["altitude_m"] ? finite(required<double>(u, "altitude_m", file), "altitude_m", file, kMaxAltitude_m)
                        : 0.0;
    try {
      m.georeference = Georeference::from_utm(utm, altitude);
    } catch (const std::exception& e) {  // GeographicLib::GeographicErr
      throw InputError(
          fmt::format("{}: origin_utm is not a valid UTM position ({})", file.string(), e.what()));
    }
  } else {
    throw InputError(fmt::format("{}: georeference needs 'origin' (lat/lon) or 'origin_utm'", file.string()));
  }
  return m;
}

}  // namespace perennial::map

#include "perennial/map/fixed_mask.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "perennial/core/error.hpp"
#include "perennial/io/regular_file.hpp"

namespace perennial::map {
namespace {

using nlohmann::json;

// Radii, widths and grow distances over this are refused (a mask marks posts, trunks, walls): a huge one
// would rasterize for minutes. And no shape may cover more cells than this (2 km x 2 km at 10 cm).
constexpr double kMaxShapeSize_m = 1000.0;
constexpr double kMaxShapeCells = 4e8;

// o[key] of a const json that is no object or lacks the key is undefined behaviour (an assert in
// nlohmann::json, found by fuzzing): a missing member reads as null instead.
const json& member(const json& o, const char* key) {
  static const json null_value;
  if (!o.is_object()) return null_value;
  const auto it = o.find(key);
  return it == o.end() ? null_value : *it;
}

struct GeoJsonReader {
  const std::filesystem::path& file;
  const Georeference& geo;
  std::vector<MaskShape> shapes;
  std::size_t feature = 0;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}: feature {}: {}", file.string(), feature, what));
  }
  Vec2 point(const json& c) const {
    if (!c.is_array() || c.size() < 2 || !c[0].is_number() || !c[1].is_number())
      fail("a position is not [lon, lat]");
    const double lon = c[0].get<double>(), lat = c[1].get<double>();
    if (!std::isfinite(lon) || !std::isfinite(lat) || std::abs(lat) > 90.0 || std::abs(lon) > 180.0)
      fail(fmt::format("position [{}, {}] is not a WGS84 longitude/latitude", lon, lat));
    const EnuPoint e = geo.to_local(GeoPoint{lat, lon, geo.origin().altitude_m});
    return {e.east, e.north};
  }
  std::vector<Vec2> line(const json& c) const {
    if (!c.is_array()) fail("coordinates are not an array");
    std::vector<Vec2> out;
    for (const auto& p : c) out.push_back(point(p));
    return out;
  }
  void polygon(const json& c) {
    if (!c.is_array() || c.empty()) fail("a polygon has no ring");
    MaskShape s;
    for (const auto& ring : c) {
      s.rings.push_back(line(ring));
      if (s.rings.back().size() < 3) fail("a polygon ring has fewer than 3 positions");
    }
    shapes.push_back(std::move(s));
  }
  void geometry(const json& g, const json& properties, const MaskRasterOptions& o) {
    if (!g.is_object() || !g.contains("type")) fail("no geometry type");
    const std::string type = member(g, "type").get<std::string>();
    const auto prop = [&](const char* key, double fallback) {
      return properties.is_object() && properties.contains(key) && properties[key].is_number()
                 ? properties[key].get<double>()
                 : fallback;
    };
    if (type == "GeometryCollection") {
      for (const auto& sub : member(g, "geometries")) geometry(sub, properties, o);
      return;
    }
    if (!g.contains("coordinates")) fail(fmt::format("{} without coordinates", type));
    const json& c = member(g, "coordinates");
    if (type == "Polygon") {
      polygon(c);
    } else if (type == "MultiPolygon") {
      for (const auto& p : c) polygon(p);
    } else if (type == "Point" || type == "MultiPoint") {
      const double r = prop("radius_m", o.default_radius_m);
      if (!(r >= 0.0 && r <= kMaxShapeSize_m))
        fail(fmt::format("radius_m {} is not in [0, {}] m", r, kMaxShapeSize_m));
      const auto add = [&](const json& p) { shapes.push_back({MaskShape::Kind::kDisc, {{point(p)}}, r}); };
      if (type == "Point")
        add(c);
      else
        for (const auto& p : c) add(p);
    } else if (type == "LineString" || type == "MultiLineString") {
      const double w = prop("width_m", o.default_width_m);
      if (!(w >= 0.0 && w <= kMaxShapeSize_m))
        fail(fmt::format("width_m {} is not in [0, {}] m", w, kMaxShapeSize_m));
      const auto band = [&](const json& l) {
        std::vector<Vec2> positions = line(l);
        if (positions.empty()) fail("a LineString has no position");
        shapes.push_back({MaskShape::Kind::kBand, {std::move(positions)}, w});
      };
      if (type == "LineString")
        band(c);
      else
        for (const auto& l : c) band(l);
    } else {
      fail(fmt::format("unsupported geometry type '{}'", type));
    }
  }
};

bool inside_ring(const std::vector<Vec2>& ring, Vec2 p) {
  bool in = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Vec2 a = ring[i], b = ring[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  const double t = len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

double distance_to_polyline(const std::vector<Vec2>& line, Vec2 p) {
  double d = std::numeric_limits<double>::infinity();
  if (line.size() == 1) return std::hypot(p.x - line[0].x, p.y - line[0].y);
  for (std::size_t i = 0; i + 1 < line.size(); ++i)
    d = std::min(d, distance_to_segment(p, line[i], line[i + 1]));
  return d;
}

bool covers(const MaskShape& s, Vec2 p, double grow) {
  switch (s.kind) {
    case MaskShape::Kind::kDisc:
      return std::hypot(p.x - s.rings[0][0].x, p.y - s.rings[0][0].y) <= s.size_m + grow;
    case MaskShape::Kind::kBand:
      return distance_to_polyline(s.rings[0], p) <= 0.5 * s.size_m + grow;
    case MaskShape::Kind::kPolygon: {
      bool in = inside_ring(s.rings[0], p);
      for (std::size_t h = 1; in && h < s.rings.size(); ++h) in = !inside_ring(s.rings[h], p);
      if (!in && grow > 0.0) in = distance_to_polyline(s.rings[0], p) <= grow;
      return in;
    }
  }
  return false;
}

}  // namespace

std::vector<MaskShape> read_mask_geojson(const std::filesystem::path& file,
                                         const Georeference& georeference) {
  io::require_regular_file(file, "GeoJSON file");
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}: cannot open GeoJSON file", file.string()));
  json root;
  try {
    root = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(fmt::format("{}: not valid JSON ({})", file.string(), e.what()));
  }
  GeoJsonReader reader{file, georeference, {}, 0};
  const MaskRasterOptions defaults;
  try {
    const std::string type = root.value("type", "");
    if (type == "FeatureCollection") {
      for (const auto& f : member(root, "features")) {
        reader.geometry(member(f, "geometry"), f.value("properties", json::object()), defaults);
        ++reader.feature;
      }
    } else if (type == "Feature") {
      reader.geometry(member(root, "geometry"), root.value("properties", json::object()), defaults);
    } else {
      reader.geometry(root, json::object(), defaults);
    }
  } catch (const json::exception& e) {
    reader.fail(fmt::format("malformed GeoJSON ({})", e.what()));
  }
  return std::move(reader.shapes);
}

MaskRasterStats rasterize_mask(const TileStore& store, const std::vector<MaskShape>& shapes,
                               const MaskRasterOptions& options) {
  const TileGrid& grid = store.grid();
  if (!(std::abs(options.grow_m) <= kMaxShapeSize_m))
    throw OptionsError(fmt::format("mask grow distance {} m: at most {} m", options.grow_m, kMaxShapeSize_m));
  std::map<TileKey, Tile> touched;
  MaskRasterStats stats;
  stats.shapes = shapes.size();
  const auto tile_for = [&](TileKey key) -> Tile& {
    auto it = touched.find(key);
    if (it == touched.end()) {
      Tile t = store.load(key).value_or(Tile::unknown(key, grid.cells_per_side()));
      if (options.replace) t.fixed.clear();
      t.ensure_mask();
      it = touched.emplace(key, std::move(t)).first;
    }
    return it->second;
  };
  for (const MaskShape& s : shapes) {
    double min_x = 1e300, min_y = 1e300, max_x = -1e300, max_y = -1e300;
    for (const auto& ring : s.rings)
      for (const Vec2& p : ring) {
        min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
        min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
      }
    const double pad = options.grow_m + (s.kind == MaskShape::Kind::kPolygon ? 0.0 : s.size_m);
    const double cells = (max_x - min_x + 2 * pad) * (max_y - min_y + 2 * pad) * grid.inverse_resolution() *
                         grid.inverse_resolution();
    if (!(cells <= kMaxShapeCells))
      throw InputError(fmt::format("mask shape {}: {:.0f} m x {:.0f} m is more than {:.0f} cells",
                                   &s - shapes.data() + 1, max_x - min_x + 2 * pad, max_y - min_y + 2 * pad,
                                   kMaxShapeCells));
    const CellIndex lo = grid.cell_of({min_x - pad, min_y - pad}),
                    hi = grid.cell_of({max_x + pad, max_y + pad});
    for (std::int64_t cy = lo.y; cy <= hi.y; ++cy)
      for (std::int64_t cx = lo.x; cx <= hi.x; ++cx) {
        const CellIndex c{cx, cy};
        if (!covers(s, grid.cell_center(c), options.grow_m)) continue;
        Tile& t = tile_for(grid.tile_of(c));
        std::uint8_t& f = t.fixed[t.index(grid.local_of(c))];
        if (f == 0) ++stats.fixed_cells;
        f = 1;
      }
  }
  for (const auto& [key, tile] : touched) store.save_mask(tile);
  stats.tiles = touched.size();
  return stats;
}

}  // namespace perennial::map

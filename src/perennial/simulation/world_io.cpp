#include "perennial/simulation/world_io.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <map>
#include <numbers>

#include "perennial/core/error.hpp"
#include "perennial/simulation/truth.hpp"

namespace perennial::simulation {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Reader {
  std::string file;
  static int line(const YAML::Node& n) { return n.Mark().line + 1; }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& what) const {
    throw InputError(fmt::format("{}:{}: {}", file, line(n), what));
  }
  /// `node` must be a map whose keys are all in `allowed`, each once (yaml-cpp keeps duplicated keys
  /// and reads the first: a later one would be silently ignored).
  void keys(const YAML::Node& node, std::initializer_list<const char*> allowed, const char* where) const {
    if (!node.IsMap()) fail(node, fmt::format("{} must be a map of keys", where));
    std::map<std::string, int> seen;
    for (const auto& kv : node) {
      const YAML::Node k = kv.first;
      if (!k.IsScalar()) fail(k, fmt::format("{}: a key must be a plain name", where));
      const std::string name = k.Scalar();
      if (const auto [at, fresh] = seen.emplace(name, line(k)); !fresh)
        fail(k, fmt::format("duplicated key '{}' in {} (first at line {})", name, where, at->second));
      bool known = false;
      for (const char* a : allowed) known = known || name == a;
      if (!known) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(k, fmt::format("unknown key '{}' in {} (known: {})", name, where, list));
      }
    }
  }
  /// An optional list: absent or null = empty; anything else must be a sequence.
  YAML::Node list(const YAML::Node& node, const char* key) const {
    const YAML::Node n = node[key];
    if (n && !n.IsNull() && !n.IsSequence()) fail(n, fmt::format("'{}' must be a list", key));
    return n && n.IsSequence() ? n : YAML::Node(YAML::NodeType::Sequence);
  }
  template <typename T>
  T get(const YAML::Node& node, const char* key) const {
    const YAML::Node n = node[key];
    if (!n) fail(node, fmt::format("missing key '{}'", key));
    if (!n.IsScalar()) fail(n, fmt::format("'{}' must be a single value", key));
    try {
      T v = n.as<T>();
      if constexpr (std::is_floating_point_v<T>)
        if (!std::isfinite(v)) fail(n, fmt::format("'{}' is not finite", key));
      return v;
    } catch (const YAML::Exception& e) {
      fail(n, fmt::format("'{}': {}", key, e.msg));
    }
  }
  template <typename T>
  T get_or(const YAML::Node& node, const char* key, T fallback) const {
    return node[key] ? get<T>(node, key) : fallback;
  }
  Vec2 point(const YAML::Node& n) const {
    if (!n.IsSequence() || n.size() != 2) fail(n, "a point must be [x, y]");
    Vec2 p;
    try {
      p = {n[0].as<double>(), n[1].as<double>()};
    } catch (const YAML::Exception& e) {
      fail(n, e.msg);
    }
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) fail(n, "a point's coordinates must be finite");
    return p;
  }
  Vec2 point_key(const YAML::Node& node, const char* key) const {
    if (!node[key]) fail(node, fmt::format("missing key '{}'", key));
    return point(node[key]);
  }
};

bool default_fixed(StructureKind k) {
  return k == StructureKind::kBuilding || k == StructureKind::kTreeTrunk ||
         k == StructureKind::kStreetLight || k == StructureKind::kPost;
}

Material default_material(StructureKind k) {
  switch (k) {
    case StructureKind::kTreeTrunk:
      return Material::kBark;
    case StructureKind::kCanopy:
    case StructureKind::kBush:
    case StructureKind::kWall:
      return Material::kFoliage;
    case StructureKind::kStreetLight:
    case StructureKind::kPost:
      return Material::kMetal;
    default:
      return Material::kConcrete;
  }
}

}  // namespace

World read_world_yaml(const std::filesystem::path& path) {
  Reader r{path.string()};
  WorldSource src;
  src.file = r.file;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::BadFile&) {
    throw InputError(fmt::format("{}: cannot open", r.file));
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}:{}: {}", r.file, e.mark.line + 1, e.msg));
  }
  if (!root.IsMap())
    throw InputError(
        fmt::format("{}: not a world file (expected a map with format: perennial-world)", r.file));
  r.keys(root,
         {"format", "version", "name", "origin", "route", "parking_rows", "parking_spaces", "structures",
          "moving_paths"},
         "the world file");
  if (r.get<std::string>(root, "format") != "perennial-world")
    r.fail(root["format"], "'format' must be perennial-world");
  if (r.get<int>(root, "version") != 1) r.fail(root["version"], "unsupported 'version' (expected 1)");
  World w;
  w.name = r.get_or<std::string>(root, "name", "unnamed lot");
  if (const YAML::Node o = root["origin"]) {
    r.keys(o, {"latitude_deg", "longitude_deg", "altitude_m"}, "origin");
    w.origin = {r.get<double>(o, "latitude_deg"), r.get<double>(o, "longitude_deg"),
                r.get<double>(o, "altitude_m")};
    src.origin_line = Reader::line(o);
  }
  const YAML::Node route = root["route"];
  if (!route) r.fail(root, "missing key 'route'");
  r.keys(route,
         {"waypoints", "corner_radius_m", "cruise_speed_mps", "max_lateral_accel_mps2", "max_accel_mps2",
          "max_decel_mps2", "start_standstill_s", "end_standstill_s", "stops", "max_lateral_deviation_m"},
         "route");
  src.route_line = Reader::line(route);
  const YAML::Node wps = route["waypoints"];
  if (!wps || !wps.IsSequence()) r.fail(wps ? wps : route, "route.waypoints must be a list of [x, y]");
  for (const auto& p : wps) {
    w.route.waypoints.push_back(r.point(p));
    src.waypoint_lines.push_back(Reader::line(p));
  }
  RouteSpec& rs = w.route;
  rs.corner_radius_m = r.get_or(route, "corner_radius_m", rs.corner_radius_m);
  rs.cruise_speed_mps = r.get_or(route, "cruise_speed_mps", rs.cruise_speed_mps);
  rs.max_lateral_accel_mps2 = r.get_or(route, "max_lateral_accel_mps2", rs.max_lateral_accel_mps2);
  rs.max_accel_mps2 = r.get_or(route, "max_accel_mps2", rs.max_accel_mps2);
  rs.max_decel_mps2 = r.get_or(route, "max_decel_mps2", rs.max_decel_mps2);
  rs.start_standstill_s = r.get_or(route, "start_standstill_s", rs.start_standstill_s);
  rs.end_standstill_s = r.get_or(route, "end_standstill_s", rs.end_standstill_s);
  rs.max_lateral_deviation_m = r.get_or(route, "max_lateral_deviation_m", rs.max_lateral_deviation_m);
  for (const auto& s : r.list(route, "stops")) {
    r.keys(s, {"s_m", "duration_s"}, "a route stop");
    rs.stops.push_back({r.get<double>(s, "s_m"), r.get<double>(s, "duration_s")});
    src.stop_lines.push_back(Reader::line(s));
  }
  for (const auto& row : r.list(root, "parking_rows")) {
    r.keys(row,
           {"area", "id_prefix", "first_center", "direction_deg", "count", "yaw_deg", "length_m", "width_m",
            "pitch_m"},
           "a parking row");
    const std::string area = r.get<std::string>(row, "area");
    const std::string prefix = r.get_or<std::string>(row, "id_prefix", area);
    const Vec2 first = r.point_key(row, "first_center");
    const double dir = r.get<double>(row, "direction_deg") * kDeg;
    const int count = r.get<int>(row, "count");
    // Bounded before the spaces are made: a count of 2e9 would allocate for minutes (1000 spaces: 2.5 km).
    constexpr int kMaxRowSpaces = 1000;
    if (count < 1 || count > kMaxRowSpaces)
      r.fail(row["count"], fmt::format("'count' must be in 1..{}", kMaxRowSpaces));
    const double yaw = r.get<double>(row, "yaw_deg") * kDeg;
    const double len = r.get_or(row, "length_m", 5.0), wid = r.get_or(row, "width_m", 2.5);
    const double pitch = r.get_or(row, "pitch_m", wid);
    const std::size_t base = w.spaces.size();
    for (int k = 0; k < count; ++k) {
      w.spaces.push_back({fmt::format("{}-{:03d}", prefix, base + static_cast<std::size_t>(k) + 1),
                          area,
                          {first.x + k * pitch * std::cos(dir), first.y + k * pitch * std::sin(dir)},
                          yaw,
                          len,
                          wid});
      src.space_lines.push_back(Reader::line(row));
    }
  }
  for (const auto& s : r.list(root, "parking_spaces")) {
    r.keys(s, {"id", "area", "center", "yaw_deg", "length_m", "width_m"}, "a parking space");
    w.spaces.push_back({r.get<std::string>(s, "id"), r.get_or<std::string>(s, "area", "A"),
                        r.point_key(s, "center"), r.get<double>(s, "yaw_deg") * kDeg,
                        r.get_or(s, "length_m", 5.0), r.get_or(s, "width_m", 2.5)});
    src.space_lines.push_back(Reader::line(s));
  }
  int counter = 0;
  for (const auto& s : r.list(root, "structures")) {
    r.keys(s, {"id", "kind", "fixed", "material", "shapes"}, "a structure");
    Structure st;
    try {
      st.kind = structure_kind_from_string(r.get<std::string>(s, "kind"));
      st.material =
          s["material"] ? material_from_string(r.get<std::string>(s, "material")) : default_material(st.kind);
    } catch (const OptionsError& e) {
      r.fail(s, e.what());
    }
    st.id = r.get_or<std::string>(s, "id", fmt::format("{}-{:03d}", to_string(st.kind), ++counter));
    st.fixed = r.get_or(s, "fixed", default_fixed(st.kind));
    const YAML::Node shapes = s["shapes"];
    if (!shapes || !shapes.IsSequence() || shapes.size() == 0)
      r.fail(s, "a structure needs a list of 'shapes'");
    for (const auto& sh : shapes) {
      if (!sh.IsMap()) r.fail(sh, "a shape must be a map of keys");
      const std::string type = r.get<std::string>(sh, "type");
      if (type == "box")
        r.keys(sh, {"type", "center", "yaw_deg", "length_m", "width_m", "z_min_m", "z_max_m"}, "a box shape");
      else if (type == "cylinder" || type == "ellipsoid")
        r.keys(sh, {"type", "center", "radius_m", "z_min_m", "z_max_m"},
               type == "cylinder" ? "a cylinder shape" : "an ellipsoid shape");
      else
        r.fail(sh, fmt::format("unknown shape type '{}' (box, cylinder, ellipsoid)", type));
      const Vec2 c = r.point_key(sh, "center");
      const double z0 = r.get_or(sh, "z_min_m", 0.0), z1 = r.get<double>(sh, "z_max_m");
      if (type == "box")
        st.shapes.push_back(BoxShape{c, r.get_or(sh, "yaw_deg", 0.0) * kDeg, r.get<double>(sh, "length_m"),
                                     r.get<double>(sh, "width_m"), z0, z1});
      else if (type == "cylinder")
        st.shapes.push_back(CylinderShape{c, r.get<double>(sh, "radius_m"), z0, z1});
      else
        st.shapes.push_back(EllipsoidShape{c, r.get<double>(sh, "radius_m"), z0, z1});
    }
    w.structures.push_back(std::move(st));
    src.structure_lines.push_back(Reader::line(s));
  }
  for (const auto& p : r.list(root, "moving_paths")) {
    r.keys(p, {"id", "kind", "points"}, "a moving path");
    MovingPath mp;
    mp.id = r.get<std::string>(p, "id");
    const std::string kind = r.get<std::string>(p, "kind");
    if (kind != "pedestrian" && kind != "car_loop")
      r.fail(p, "moving path 'kind' must be pedestrian or car_loop");
    mp.pedestrian = kind == "pedestrian";
    const YAML::Node pts = p["points"];
    if (!pts || !pts.IsSequence()) r.fail(p, "moving path needs 'points'");
    for (const auto& q : pts) mp.points.push_back(r.point(q));
    w.moving_paths.push_back(std::move(mp));
    src.moving_path_lines.push_back(Reader::line(p));
  }
  check_world(w, &src);
  return w;
}

void write_world_yaml(const World& w, const std::filesystem::path& file) {
  YAML::Emitter out;
  out.SetDoublePrecision(9);
  out << YAML::Comment(
      "perennial world file (docs/world-format.md). Local ENU frame of 'origin' [m]: x east, y north.");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "perennial-world";
  out << YAML::Key << "version" << YAML::Value << 1;
  out << YAML::Key << "name" << YAML::Value << w.name;
  out << YAML::Key << "origin" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "latitude_deg" << YAML::Value << w.origin.latitude_deg;
  out << YAML::Key << "longitude_deg" << YAML::Value << w.origin.longitude_deg;
  out << YAML::Key << "altitude_m" << YAML::Value << w.origin.altitude_m << YAML::EndMap;
  const RouteSpec& rs = w.route;
  out << YAML::Key << "route" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "waypoints" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const Vec2& p : rs.waypoints) out << YAML::Flow << YAML::BeginSeq << p.x << p.y << YAML::EndSeq;
  out << YAML::EndSeq;
  out << YAML::Key << "corner_radius_m" << YAML::Value << rs.corner_radius_m;
  out << YAML::Key << "cruise_speed_mps" << YAML::Value << rs.cruise_speed_mps;
  out << YAML::Key << "max_lateral_accel_mps2" << YAML::Value << rs.max_lateral_accel_mps2;
  out << YAML::Key << "max_accel_mps2" << YAML::Value << rs.max_accel_mps2;
  out << YAML::Key << "max_decel_mps2" << YAML::Value << rs.max_decel_mps2;
  out << YAML::Key << "start_standstill_s" << YAML::Value << rs.start_standstill_s;
  out << YAML::Key << "end_standstill_s" << YAML::Value << rs.end_standstill_s;
  out << YAML::Key << "max_lateral_deviation_m" << YAML::Value << rs.max_lateral_deviation_m;
  out << YAML::Key << "stops" << YAML::Value << YAML::BeginSeq;
  for (const RouteStop& s : rs.stops)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "s_m" << YAML::Value << s.s_m << YAML::Key
        << "duration_s" << YAML::Value << s.duration_s << YAML::EndMap;
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "parking_spaces" << YAML::Value << YAML::BeginSeq;
  for (const ParkingSpace& s : w.spaces) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << s.id << YAML::Key << "area" << YAML::Value << s.area;
    out << YAML::Key << "center" << YAML::Value << YAML::Flow << YAML::BeginSeq << s.center.x << s.center.y
        << YAML::EndSeq;
    out << YAML::Key << "yaw_deg" << YAML::Value << s.yaw / kDeg;
    out << YAML::Key << "length_m" << YAML::Value << s.length << YAML::Key << "width_m" << YAML::Value
        << s.width;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "structures" << YAML::Value << YAML::BeginSeq;
  for (const Structure& s : w.structures) {
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << s.id;
    out << YAML::Key << "kind" << YAML::Value << to_string(s.kind);
    out << YAML::Key << "fixed" << YAML::Value << s.fixed;
    out << YAML::Key << "material" << YAML::Value << to_string(s.material);
    out << YAML::Key << "shapes" << YAML::Value << YAML::BeginSeq;
    for (const Shape& shape : s.shapes) {
      out << YAML::Flow << YAML::BeginMap;
      std::visit(
          [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            const char* type = std::is_same_v<T, BoxShape>        ? "box"
                               : std::is_same_v<T, CylinderShape> ? "cylinder"
                                                                  : "ellipsoid";
            out << YAML::Key << "type" << YAML::Value << type;
            out << YAML::Key << "center" << YAML::Value << YAML::Flow << YAML::BeginSeq << v.center.x
                << v.center.y << YAML::EndSeq;
            if constexpr (std::is_same_v<T, BoxShape>) {
              out << YAML::Key << "yaw_deg" << YAML::Value << v.yaw / kDeg;
              out << YAML::Key << "length_m" << YAML::Value << v.length << YAML::Key << "width_m"
                  << YAML::Value << v.width;
            } else {
              out << YAML::Key << "radius_m" << YAML::Value << v.radius;
            }
            out << YAML::Key << "z_min_m" << YAML::Value << v.z_min << YAML::Key << "z_max_m" << YAML::Value
                << v.z_max;
          },
          shape);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "moving_paths" << YAML::Value << YAML::BeginSeq;
  for (const MovingPath& p : w.moving_paths) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << p.id;
    out << YAML::Key << "kind" << YAML::Value << (p.pedestrian ? "pedestrian" : "car_loop");
    out << YAML::Key << "points" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const Vec2& q : p.points) out << YAML::Flow << YAML::BeginSeq << q.x << q.y << YAML::EndSeq;
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  std::ofstream os(file);
  os << out.c_str() << "\n";
  if (!os) throw InputError(fmt::format("{}: cannot write", file.string()));
}

void write_fixed_structures_geojson(const World& world, const std::filesystem::path& file) {
  const Georeference geo = world.georeference();
  const std::vector<Footprint> fps = fixed_structure_footprints(world);
  std::string js = "{\n\"type\": \"FeatureCollection\",\n\"features\": [\n";
  auto lonlat = [&](Vec2 p) {
    const GeoPoint g = geo.to_geographic({p.x, p.y, 0.0});
    return fmt::format("[{:.9f}, {:.9f}]", g.longitude_deg, g.latitude_deg);
  };
  double z_top = 0.0;
  for (std::size_t i = 0; i < fps.size(); ++i) {
    const Footprint& f = fps[i];
    for (const Structure& s : world.structures)
      if (s.id == f.id)
        for (const Shape& sh : s.shapes)
          z_top = std::max(z_top, std::visit([](const auto& v) { return v.z_max; }, sh));
    std::string geometry;
    if (f.circle) {
      geometry = fmt::format("{{\"type\": \"Point\", \"coordinates\": {}}}", lonlat(f.center));
    } else {
      std::string ring;
      for (const Vec2& p : f.polygon) ring += lonlat(p) + ", ";
      ring += lonlat(f.polygon.front());
      geometry = fmt::format("{{\"type\": \"Polygon\", \"coordinates\": [[{}]]}}", ring);
    }
    std::string props = fmt::format("\"id\": \"{}\", \"kind\": \"{}\", \"fixed\": true, \"z_max_m\": {:.3f}",
                                    f.id, f.kind, z_top);
    if (f.circle) props += fmt::format(", \"radius_m\": {:.3f}", f.radius);
    js += fmt::format("{{\"type\": \"Feature\", \"properties\": {{{}}}, \"geometry\": {}}}{}\n", props,
                      geometry, i + 1 < fps.size() ? "," : "");
    z_top = 0.0;
  }
  js += "]\n}\n";
  std::ofstream os(file);
  os << js;
  if (!os) throw InputError(fmt::format("{}: cannot write", file.string()));
}

}  // namespace perennial::simulation

#include "perennial/map/map_generations.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>

#include "perennial/core/error.hpp"
#include "perennial/io/atomic_file.hpp"
#include "perennial/map/map_location.hpp"
#include "perennial/map/map_lock.hpp"
#include "perennial/map/map_transfer.hpp"
#include "perennial/map/pg_map_store.hpp"

namespace perennial::map {
namespace fs = std::filesystem;
namespace {

constexpr const char* kFormat = "perennial-map-generation";
constexpr int kVersion = 1;
constexpr std::size_t kMaxTiles = 10'000'000;  // bounds a manifest read from disk
constexpr std::uintmax_t kMaxManifestBytes = 1u << 30;

bool parse_int(std::string_view s, std::int64_t& out) {
  if (s.empty() || s.size() > 19) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

std::string read_small_file(const fs::path& file, std::size_t limit) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read", file.string()));
  std::string s(limit + 1, '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  s.resize(static_cast<std::size_t>(in.gcount()));
  if (s.size() > limit) throw InputError(fmt::format("{}: larger than {} bytes", file.string(), limit));
  return s;
}

fs::path pruned_marker(const fs::path& dir) { return dir / "generations" / "pruned.yaml"; }

GenerationInfo plain_info(const TileTable& t) {
  GenerationInfo i;
  i.generation = 0;
  i.mode = "initial";
  i.tiles = t.size();
  return i;
}

std::int64_t head_or_zero(const fs::path& dir) { return read_head(dir).value_or(0); }

/// Manifest numbers present in generations/ (N.yaml), sorted.
std::vector<std::int64_t> manifest_numbers(const fs::path& dir) {
  std::vector<std::int64_t> n;
  const fs::path g = dir / "generations";
  if (!fs::is_directory(g)) return n;
  for (const auto& e : fs::directory_iterator(g)) {
    const std::string name = e.path().filename().string();
    if (!name.ends_with(".yaml")) continue;
    std::int64_t v = 0;
    if (parse_int(std::string_view(name).substr(0, name.size() - 5), v) && v >= 1 &&
        name == fmt::format("{}.yaml", v))
      n.push_back(v);
  }
  std::sort(n.begin(), n.end());
  return n;
}

}  // namespace

std::string plain_tile_name(TileKey k) { return fmt::format("tile_{}_{}.png", k.x, k.y); }
std::string generation_tile_name(TileKey k, std::int64_t g) {
  return fmt::format("tile_{}_{}.g{}.png", k.x, k.y, g);
}

namespace {
/// tile_<x>_<y><rest>: the key and <rest>, with x and y exact decimal int32 (no leading zeros or '+').
std::optional<std::pair<TileKey, std::string_view>> parse_key_prefix(std::string_view name) {
  if (!name.starts_with("tile_")) return std::nullopt;
  name.remove_prefix(5);
  std::int32_t v[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    const auto [p, ec] = std::from_chars(name.data(), name.data() + name.size(), v[i]);
    if (ec != std::errc()) return std::nullopt;
    const std::size_t used = static_cast<std::size_t>(p - name.data());
    name.remove_prefix(used);
    if (i == 0) {
      if (!name.starts_with("_")) return std::nullopt;
      name.remove_prefix(1);
    }
  }
  return std::pair{TileKey{v[0], v[1]}, name};
}
}  // namespace

std::optional<TileKey> parse_plain_tile_name(const std::string& name) {
  const auto p = parse_key_prefix(name);
  if (!p || p->second != ".png" || plain_tile_name(p->first) != name) return std::nullopt;
  return p->first;
}

std::optional<std::pair<TileKey, std::int64_t>> parse_generation_tile_name(const std::string& name) {
  const auto p = parse_key_prefix(name);
  if (!p) return std::nullopt;
  std::string_view rest = p->second;
  if (!rest.starts_with(".g") || !rest.ends_with(".png")) return std::nullopt;
  std::int64_t g = 0;
  if (!parse_int(rest.substr(2, rest.size() - 6), g) || g < 1) return std::nullopt;
  if (generation_tile_name(p->first, g) != name) return std::nullopt;
  return std::pair{p->first, g};
}

TileTable scan_plain_tiles(const fs::path& dir) {
  TileTable t;
  const fs::path d = dir / "tiles";
  if (!fs::is_directory(d)) return t;
  for (const auto& entry : fs::directory_iterator(d)) {
    const std::string name = entry.path().filename().string();
    if (const auto key = parse_plain_tile_name(name)) {
      t.emplace(*key, name);
      continue;
    }
    if (name.starts_with(".") || parse_generation_tile_name(name)) continue;  // temp files, generations
    if (name.starts_with("tile_") && name.ends_with(".png"))
      spdlog::warn("{}: not a tile name (tile_<ix>_<iy>.png with plain integers): ignored",
                   entry.path().string());
  }
  return t;
}

std::optional<std::int64_t> read_head(const fs::path& dir) {
  const fs::path file = dir / "HEAD";
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  std::string s = read_small_file(file, 64);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  std::int64_t n = 0;
  if (!parse_int(s, n) || n < 0)
    throw InputError(fmt::format("{}: not a generation number: '{}'", file.string(), s.substr(0, 20)));
  return n;
}

void write_head(const fs::path& dir, std::int64_t generation) {
  io::write_file_atomically(dir / "HEAD", fmt::format("{}\n", generation));
}

fs::path generation_manifest_path(const fs::path& dir, std::int64_t generation) {
  return dir / "generations" / fmt::format("{}.yaml", generation);
}

std::int64_t oldest_generation(const fs::path& dir) {
  const fs::path m = pruned_marker(dir);
  if (!fs::exists(m)) return 0;
  try {
    const YAML::Node y = YAML::Load(read_small_file(m, 4096));
    const auto v = y["oldest"].as<std::int64_t>();
    if (v < 0) throw InputError(fmt::format("{}: negative oldest generation", m.string()));
    return v;
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: {}", m.string(), e.what()));
  }
}

Generation read_generation(const fs::path& dir, std::int64_t n) {
  if (n < oldest_generation(dir))
    throw InputError(fmt::format("{}: generation {} was pruned (oldest kept: {})", dir.string(), n,
                                 oldest_generation(dir)));
  if (n == 0) {
    Generation g;
    g.tiles = scan_plain_tiles(dir);
    g.info = plain_info(g.tiles);
    return g;
  }
  const fs::path file = generation_manifest_path(dir, n);
  if (!fs::exists(file))
    throw InputError(fmt::format("{}: no such generation (manifest missing)", file.string()));
  if (fs::file_size(file) > kMaxManifestBytes)
    throw InputError(fmt::format("{}: manifest larger than {} bytes", file.string(), kMaxManifestBytes));
  Generation g;
  try {
    const YAML::Node y = YAML::LoadFile(file.string());
    if (!y["format"] || y["format"].as<std::string>() != kFormat)
      throw InputError(fmt::format("{}: not a {} manifest", file.string(), kFormat));
    if (y["version"].as<int>() != kVersion)
      throw InputError(fmt::format("{}: version {} (this program reads {})", file.string(),
                                   y["version"].as<int>(), kVersion));
    GenerationInfo& i = g.info;
    i.generation = y["generation"].as<std::int64_t>();
    if (i.generation != n)
      throw InputError(fmt::format("{}: says generation {}, expected {}", file.string(), i.generation, n));
    i.parent = y["parent"].as<std::int64_t>();
    if (i.parent < 0 || i.parent >= n)
      throw InputError(fmt::format("{}: parent {} is not an older generation", file.string(), i.parent));
    i.date = y["date"] ? y["date"].as<std::string>() : "";
    i.drive = y["drive"] ? y["drive"].as<std::string>() : "";
    i.mode = y["mode"] ? y["mode"].as<std::string>() : "";
    i.tiles_written = y["tiles_written"] ? y["tiles_written"].as<std::uint64_t>() : 0;
    i.cells_changed = y["cells_changed"] ? y["cells_changed"].as<std::uint64_t>() : 0;
    i.rollback_of = y["rollback_of"] ? y["rollback_of"].as<std::int64_t>() : -1;
    const YAML::Node tiles = y["tiles"];
    if (!tiles || !tiles.IsSequence()) throw InputError(fmt::format("{}: no tiles table", file.string()));
    if (tiles.size() > kMaxTiles)
      throw InputError(fmt::format("{}: {} tiles (at most {})", file.string(), tiles.size(), kMaxTiles));
    for (const auto& t : tiles) {
      if (!t.IsSequence() || t.size() != 3)
        throw InputError(fmt::format("{}: a tile entry is not [ix, iy, file]", file.string()));
      const TileKey key{t[0].as<std::int32_t>(), t[1].as<std::int32_t>()};
      const auto name = t[2].as<std::string>();
      const auto gen = parse_generation_tile_name(name);
      const bool ok = (parse_plain_tile_name(name) == key) || (gen && gen->first == key && gen->second <= n);
      if (!ok)
        throw InputError(fmt::format("{}: '{}' is not a file of tile ({}, {}) in generation {}",
                                     file.string(), name.substr(0, 80), key.x, key.y, n));
      if (!g.tiles.emplace(key, name).second)
        throw InputError(fmt::format("{}: tile ({}, {}) listed twice", file.string(), key.x, key.y));
    }
    i.tiles = g.tiles.size();
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}:{}: {}", file.string(), e.mark.line + 1, e.msg));
  }
  return g;
}

void write_generation_manifest(const fs::path& dir, const Generation& g) {
  fs::create_directories(dir / "generations");
  const GenerationInfo& i = g.info;
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kFormat;
  out << YAML::Key << "version" << YAML::Value << kVersion;
  out << YAML::Key << "generation" << YAML::Value << i.generation;
  out << YAML::Key << "parent" << YAML::Value << i.parent;
  out << YAML::Key << "date" << YAML::Value << i.date;
  out << YAML::Key << "drive" << YAML::Value << i.drive;
  out << YAML::Key << "mode" << YAML::Value << i.mode;
  out << YAML::Key << "tiles_written" << YAML::Value << i.tiles_written;
  out << YAML::Key << "cells_changed" << YAML::Value << i.cells_changed;
  if (i.rollback_of >= 0) out << YAML::Key << "rollback_of" << YAML::Value << i.rollback_of;
  out << YAML::Key << "tiles" << YAML::Value << YAML::BeginSeq;
  for (const auto& [k, name] : g.tiles)
    out << YAML::Flow << YAML::BeginSeq << k.x << k.y << name << YAML::EndSeq;
  out << YAML::EndSeq << YAML::EndMap;
  io::write_file_atomically(generation_manifest_path(dir, i.generation), std::string(out.c_str()) + "\n");
}

std::vector<GenerationInfo> list_generations(const fs::path& dir) {
  if (is_database_uri(dir.string())) return PgMapStore::open(dir.string())->generations();
  std::vector<GenerationInfo> out;
  const std::int64_t head = head_or_zero(dir), oldest = oldest_generation(dir);
  if (oldest == 0) out.push_back(plain_info(scan_plain_tiles(dir)));
  for (const std::int64_t n : manifest_numbers(dir))
    if (n >= oldest && n <= head) out.push_back(read_generation(dir, n).info);
  return out;
}

std::string utc_now_iso8601() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::int64_t rollback_map(const fs::path& dir, std::optional<std::int64_t> target, bool wait) {
  if (is_database_uri(dir.string())) return PgMapStore::open(dir.string())->rollback(target);
  const auto lock = MapLock::acquire(dir, wait);
  const auto head = read_head(dir);
  if (!head) throw OptionsError(fmt::format("{}: the map has no generations to roll back", dir.string()));
  std::int64_t to = 0;
  if (target) {
    to = *target;
  } else {  // the parent of the drive HEAD holds (a rollback holds an older generation's tiles)
    GenerationInfo source = read_generation(dir, *head).info;
    while (source.mode == "rollback" && source.generation > 0)
      source = read_generation(dir, source.parent).info;
    to = source.parent;
  }
  if (to < 0 || to >= *head)
    throw OptionsError(
        fmt::format("{}: cannot roll back to generation {} (HEAD is {})", dir.string(), to, *head));
  Generation g = read_generation(dir, to);
  g.info.generation = *head + 1;
  g.info.parent = to;  // a later rollback walks further back
  g.info.rollback_of = *head;
  g.info.date = utc_now_iso8601();
  g.info.drive = "";
  g.info.mode = "rollback";
  g.info.tiles_written = 0;
  g.info.cells_changed = 0;
  write_generation_manifest(dir, g);
  write_head(dir, g.info.generation);
  return g.info.generation;
}

PruneStats prune_map(const fs::path& dir, int keep, bool wait) {
  refuse_database_map(dir.string(), "map prune");
  if (keep < 1) throw OptionsError("prune: --keep must be at least 1 (HEAD is always kept)");
  const auto lock = MapLock::acquire(dir, wait);
  PruneStats s;
  const auto head = read_head(dir);
  if (!head) return s;  // generation 0 only: nothing to prune
  std::vector<std::int64_t> committed;
  const std::int64_t oldest = oldest_generation(dir);
  if (oldest == 0) committed.push_back(0);
  for (const std::int64_t n : manifest_numbers(dir))
    if (n >= oldest && n <= *head) committed.push_back(n);
  const std::size_t k = static_cast<std::size_t>(keep);
  const std::size_t first_kept = committed.size() > k ? committed.size() - k : 0;
  std::set<std::string> used;
  for (std::size_t i = first_kept; i < committed.size(); ++i)
    for (const auto& [key, name] : read_generation(dir, committed[i]).tiles) used.insert(name);
  const std::int64_t new_oldest = committed[first_kept];
  if (new_oldest > oldest) {  // the marker first: a crash after it leaves no generation half-listed
    fs::create_directories(dir / "generations");
    io::write_file_atomically(pruned_marker(dir), fmt::format("oldest: {}\n", new_oldest));
  }
  // Manifests of dropped generations and of uncommitted ones (above HEAD).
  for (const std::int64_t n : manifest_numbers(dir))
    if (n < new_oldest || n > *head) {
      std::error_code ec;
      fs::remove(generation_manifest_path(dir, n), ec);
      if (!ec && n <= *head) ++s.generations_removed;
    }
  if (oldest == 0 && new_oldest > 0) ++s.generations_removed;  // generation 0 (its files go below)
  for (const auto& e : fs::directory_iterator(dir / "tiles")) {
    const std::string name = e.path().filename().string();
    const bool tile_file = parse_plain_tile_name(name) || parse_generation_tile_name(name);
    const bool stale_temp = name.starts_with(".tile_") && name.find(".tmp.") != std::string::npos;
    if (!(tile_file || stale_temp) || used.contains(name)) continue;
    if (tile_file && new_oldest == 0 && parse_plain_tile_name(name)) continue;  // generation 0 kept
    std::error_code ec;
    const auto bytes = fs::file_size(e.path(), ec);
    if (fs::remove(e.path(), ec)) {
      ++s.files_removed;
      s.bytes_removed += ec ? 0 : bytes;
    }
  }
  return s;
}

void checkout_map(const fs::path& dir, std::int64_t n, const fs::path& out) {
  if (is_database_uri(dir.string())) {
    pull_map(dir.string(), out, n);
    return;
  }
  const Generation g = read_generation(dir, n);
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    throw OptionsError(fmt::format("{}: exists and is not an empty folder", out.string()));
  fs::create_directories(out / "tiles");
  fs::copy_file(dir / "map.yaml", out / "map.yaml");
  for (const auto& [key, name] : g.tiles)
    fs::copy_file(dir / "tiles" / name, out / "tiles" / plain_tile_name(key));
  for (const char* sub : {"mask", "stationarity"})
    if (fs::is_directory(dir / sub))
      fs::copy(dir / sub, out / sub, fs::copy_options::recursive);
    else if (std::string(sub) == "mask")
      fs::create_directories(out / sub);
}

}  // namespace perennial::map

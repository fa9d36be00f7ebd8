#include "perennial/sensor/velodyne/pcd_io.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "perennial/core/error.hpp"
#include "perennial/io/regular_file.hpp"

namespace perennial::sensor {
namespace {

static_assert(std::endian::native == std::endian::little,
              "PCD binary data are read and written as little-endian");

struct FieldSpec {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
};

double read_value(const char* p, const FieldSpec& f) {
  auto load = [p]<typename T>(T) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  switch (f.type) {
    case 'F':
      return f.size == 8 ? load(double{}) : load(float{});
    case 'U':
      switch (f.size) {
        case 1:
          return load(std::uint8_t{});
        case 2:
          return load(std::uint16_t{});
        case 4:
          return load(std::uint32_t{});
        default:
          return load(std::uint64_t{});
      }
    default:
      switch (f.size) {
        case 1:
          return load(std::int8_t{});
        case 2:
          return load(std::int16_t{});
        case 4:
          return load(std::int32_t{});
        default:
          return load(std::int64_t{});
      }
  }
}

bool valid(const FieldSpec& f) {
  if (f.type == 'F') return f.size == 4 || f.size == 8;
  return (f.type == 'U' || f.type == 'I') && (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8);
}

}  // namespace

const std::vector<double>& PcdCloud::field(const std::string& name) const {
  const auto it = columns.find(name);
  if (it == columns.end()) throw InputError(fmt::format("PCD cloud has no field '{}'", name));
  return it->second;
}

PcdCloud read_pcd(const std::filesystem::path& file) {
  io::require_regular_file(file, "PCD file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open PCD file", file.string()));
  std::vector<FieldSpec> fields;
  PcdCloud cloud;
  std::size_t points = 0;
  bool have_points = false;
  std::string data, line;
  int line_no = 0;
  auto fail = [&](const std::string& why) {
    return InputError(fmt::format("{}: line {}: {}", file.string(), line_no, why));
  };
  while (data.empty() && std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    std::vector<std::string> values;
    for (std::string w; words >> w;) values.push_back(w);
    auto per_field = [&](auto apply) {
      if (values.size() != fields.size())
        throw fail(fmt::format("{} has {} entries for {} fields", key, values.size(), fields.size()));
      for (std::size_t i = 0; i < values.size(); ++i) apply(fields[i], values[i]);
    };
    try {
      if (key == "FIELDS") {
        for (const auto& v : values) fields.push_back({v});
      } else if (key == "SIZE") {
        per_field([](FieldSpec& f, const std::string& v) { f.size = std::stoul(v); });
      } else if (key == "TYPE") {
        per_field([](FieldSpec& f, const std::string& v) { f.type = v.empty() ? '?' : v[0]; });
      } else if (key == "COUNT") {
        per_field([](FieldSpec& f, const std::string& v) { f.count = std::stoul(v); });
      } else if (key == "WIDTH" && values.size() == 1) {
        cloud.width = std::stoul(values[0]);
      } else if (key == "HEIGHT" && values.size() == 1) {
        cloud.height = std::stoul(values[0]);
      } else if (key == "POINTS" && values.size() == 1) {
        points = std::stoul(values[0]);
        have_points = true;
      } else if (key == "DATA" && values.size() == 1) {
        data = values[0];
      }
    } catch (const std::logic_error&) {  // stoul on a non-number
      throw fail(fmt::format("bad {} line", key));
    }
  }
  if (data.empty()) throw fail("no DATA line");
  if (fields.empty()) throw fail("no FIELDS line");
  if (cloud.width != 0 && cloud.height > std::numeric_limits<std::size_t>::max() / cloud.width)
    throw fail("WIDTH x HEIGHT overflows");
  if (!have_points) points = cloud.width * cloud.height;
  if (cloud.width * cloud.height != points) throw fail("WIDTH x HEIGHT differs from POINTS");
  for (const auto& f : fields)
    if (!valid(f) || f.count == 0)
      throw fail(fmt::format("field '{}' has an unsupported SIZE/TYPE/COUNT", f.name));

  if (data != "ascii" && data != "binary")
    throw fail(fmt::format("DATA {} is not supported (ascii or binary only)", data));
  // The header's counts are bounded by the bytes left in the file before anything is allocated (a COUNT
  // or POINTS of 1e16 looped or reserved without end; found by fuzzing). A value takes at least one byte
  // (ascii) or its SIZE (binary).
  std::error_code ec;
  const std::uintmax_t file_size = std::filesystem::file_size(file, ec);
  const std::streamoff at = in.tellg();
  const std::uint64_t left = ec || at < 0 || static_cast<std::uintmax_t>(at) > file_size
                                 ? 0
                                 : file_size - static_cast<std::uintmax_t>(at);
  std::uint64_t values_per_point = 0, bytes_per_point = 0;
  for (const auto& f : fields) {
    if (f.count > left)
      throw fail(
          fmt::format("field '{}' has COUNT {}, more than the {} bytes of data", f.name, f.count, left));
    values_per_point += f.count;
    bytes_per_point += f.size * f.count;
  }
  const std::uint64_t least = data == "binary" ? bytes_per_point : values_per_point;
  if (points > left / least)
    throw fail(
        fmt::format("POINTS {} of {} bytes or more do not fit in the {} bytes of data", points, least, left));

  std::vector<std::vector<double>*> column_of;
  for (const auto& f : fields)
    for (std::size_t k = 0; k < f.count; ++k) {
      const std::string name = f.count == 1 ? f.name : fmt::format("{}_{}", f.name, k);
      cloud.field_names.push_back(name);
      auto& col = cloud.columns[name];
      col.reserve(points);
      column_of.push_back(&col);
    }

  if (data == "ascii") {
    for (std::size_t i = 0; i < points; ++i)
      for (auto* col : column_of) {
        double v;
        if (!(in >> v))
          throw InputError(fmt::format("{}: point {}: missing or bad ascii value", file.string(), i));
        col->push_back(v);
      }
  } else if (data == "binary") {
    std::size_t row = 0;
    for (const auto& f : fields) row += f.size * f.count;
    std::vector<char> bytes(row * points);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (static_cast<std::size_t>(in.gcount()) != bytes.size())
      throw InputError(fmt::format("{}: binary data cut after {} of {} points", file.string(),
                                   static_cast<std::size_t>(in.gcount()) / row, points));
    for (std::size_t i = 0; i < points; ++i) {
      const char* p = bytes.data() + i * row;
      std::size_t c = 0;
      for (const auto& f : fields)
        for (std::size_t k = 0; k < f.count; ++k, p += f.size) column_of[c++]->push_back(read_value(p, f));
    }
  } else {
    throw fail(fmt::format("DATA {} is not supported (ascii or binary only)", data));
  }
  return cloud;
}

void write_revolution_pcd(const std::filesystem::path& file, const LidarRevolution& revolution) {
  std::ofstream out(file, std::ios::binary);
  if (!out) throw InputError(fmt::format("{}: cannot write PCD file", file.string()));
  const std::size_t n = revolution.points.size();
  out << "# .PCD v0.7 - Point Cloud Data file format\n"
      << "# perennial VLP-16 revolution " << revolution.index << (revolution.complete ? "" : " (incomplete)")
      << "; sensor frame x forward y left z up [m]; time = absolute UNIX s\n"
      << "VERSION 0.7\nFIELDS x y z intensity ring time\nSIZE 4 4 4 4 2 8\nTYPE F F F F U F\nCOUNT 1 1 1 1 1 "
         "1\n"
      << "WIDTH " << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA binary\n";
  constexpr std::size_t kRow = 4 * 4 + 2 + 8;
  std::vector<char> bytes(kRow * n);
  char* p = bytes.data();
  for (const LidarPoint& q : revolution.points) {
    const float intensity = q.intensity;
    const std::uint16_t ring = q.ring;
    std::memcpy(p, &q.x, 4);
    std::memcpy(p + 4, &q.y, 4);
    std::memcpy(p + 8, &q.z, 4);
    std::memcpy(p + 12, &intensity, 4);
    std::memcpy(p + 16, &ring, 2);
    std::memcpy(p + 18, &q.time, 8);
    p += kRow;
  }
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw InputError(fmt::format("{}: write failed", file.string()));
}

}  // namespace perennial::sensor

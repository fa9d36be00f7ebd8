#include "perennial/sensor/velodyne/vlp16_calibration.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "perennial/core/error.hpp"
#include "perennial/io/regular_file.hpp"
#include "perennial/sensor/velodyne/vlp16_packet.hpp"

namespace perennial::sensor {

Vlp16Calibration Vlp16Calibration::factory_default() {
  Vlp16Calibration c;
  for (std::size_t i = 0; i < c.lasers.size(); ++i)
    c.lasers[i].vert_correction_rad = vlp16::kDefaultElevation_deg[i] * std::numbers::pi / 180.0;
  return c;
}

Vlp16Calibration Vlp16Calibration::load_yaml(const std::filesystem::path& file) {
  YAML::Node root;
  io::require_regular_file(file, "calibration file");  // a FIFO or /dev/zero would hang LoadFile
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: cannot read calibration: {}", file.string(), e.what()));
  }
  try {
    if (root["num_lasers"] && root["num_lasers"].as<int>() != vlp16::kLasers)
      throw InputError(
          fmt::format("{}: num_lasers is {}, a VLP-16 has 16", file.string(), root["num_lasers"].as<int>()));
    if (root["two_pt_correction_available"] && root["two_pt_correction_available"].as<bool>())
      throw InputError(
          fmt::format("{}: two-point distance correction (HDL-64) is not supported", file.string()));
    const YAML::Node lasers = root["lasers"];
    if (!lasers || !lasers.IsSequence() || lasers.size() != 16)
      throw InputError(fmt::format("{}: expected a 'lasers' list of 16 entries", file.string()));
    Vlp16Calibration c;
    if (root["distance_resolution"]) c.distance_resolution_m = root["distance_resolution"].as<double>();
    if (!(c.distance_resolution_m > 0.0) || !std::isfinite(c.distance_resolution_m))
      throw InputError(fmt::format("{}: distance_resolution must be positive", file.string()));
    std::array<bool, 16> seen{};
    auto get = [](const YAML::Node& n, const char* key) { return n[key] ? n[key].as<double>() : 0.0; };
    for (const YAML::Node& laser : lasers) {
      const int id = laser["laser_id"].as<int>();
      if (id < 0 || id >= 16 || seen[id])
        throw InputError(fmt::format("{}: bad or repeated laser_id {}", file.string(), id));
      if (!laser["vert_correction"])
        throw InputError(fmt::format("{}: laser {} has no vert_correction", file.string(), id));
      seen[id] = true;
      LaserCorrection& l = c.lasers[id];
      l.vert_correction_rad = get(laser, "vert_correction");
      l.rot_correction_rad = get(laser, "rot_correction");
      l.dist_correction_m = get(laser, "dist_correction");
      l.vert_offset_m = get(laser, "vert_offset_correction");
      l.horiz_offset_m = get(laser, "horiz_offset_correction");
      for (const double v : {l.rot_correction_rad, l.dist_correction_m, l.vert_offset_m, l.horiz_offset_m})
        if (!std::isfinite(v))
          throw InputError(
              fmt::format("{}: laser {} has a correction that is not finite", file.string(), id));
      if (!(std::abs(l.vert_correction_rad) <= std::numbers::pi / 2))
        throw InputError(fmt::format("{}: laser {} vert_correction {} rad is not an elevation (degrees?)",
                                     file.string(), id, l.vert_correction_rad));
    }
    return c;
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: bad calibration: {}", file.string(), e.what()));
  }
}

std::array<std::uint8_t, 16> Vlp16Calibration::rings() const {
  std::array<std::uint8_t, 16> order{};
  std::iota(order.begin(), order.end(), std::uint8_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::uint8_t a, std::uint8_t b) {
    return lasers[a].vert_correction_rad < lasers[b].vert_correction_rad;
  });
  std::array<std::uint8_t, 16> ring{};
  for (std::size_t rank = 0; rank < order.size(); ++rank) ring[order[rank]] = static_cast<std::uint8_t>(rank);
  return ring;
}

}  // namespace perennial::sensor

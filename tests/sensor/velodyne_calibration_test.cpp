#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>

#include "perennial/core/error.hpp"
#include "perennial/sensor/velodyne/vlp16_calibration.hpp"
#include "perennial/sensor/velodyne/vlp16_decoder.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_encoder.hpp"

namespace perennial::sensor {
namespace {

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto file =
      std::filesystem::temp_directory_path() / ("perennial_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(file) << text;
  return file;
}

std::string lasers_yaml(double rot0, double vert_offset0, double horiz_offset0, double dist0) {
  std::string s = "lasers:\n";
  for (int i = 0; i < 16; ++i) {
    const double el = vlp16::kDefaultElevation_deg[i] * std::numbers::pi / 180.0;
    s += "  - {laser_id: " + std::to_string(i) + ", vert_correction: " + std::to_string(el) +
         (i == 0 ? ", rot_correction: " + std::to_string(rot0) +
                       ", vert_offset_correction: " + std::to_string(vert_offset0) +
                       ", horiz_offset_correction: " + std::to_string(horiz_offset0) +
                       ", dist_correction: " + std::to_string(dist0)
                 : std::string()) +
         "}\n";
  }
  return s + "num_lasers: 16\ndistance_resolution: 0.002\n";
}

TEST(VelodyneCalibration, FactoryDefaultAndRings) {
  const auto c = Vlp16Calibration::factory_default();
  EXPECT_NEAR(c.lasers[0].vert_correction_rad, -15 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(c.lasers[15].vert_correction_rad, 15 * std::numbers::pi / 180, 1e-12);
  const auto rings = c.rings();
  EXPECT_EQ(rings[0], 0);   // -15 deg: lowest
  EXPECT_EQ(rings[1], 8);   // +1 deg
  EXPECT_EQ(rings[14], 7);  // -1 deg
  EXPECT_EQ(rings[15], 15);
}

TEST(VelodyneCalibration, SharedFileEqualsTheFactoryDefault) {
  const auto file = std::filesystem::path(PERENNIAL_SHARED_DATA_DIR) / "velodyne" / "VLP16_calibration.yaml";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "missing " << file;
  const auto c = Vlp16Calibration::load_yaml(file);
  const auto d = Vlp16Calibration::factory_default();
  EXPECT_DOUBLE_EQ(c.distance_resolution_m, 0.002);
  for (int i = 0; i < 16; ++i) {
    EXPECT_NEAR(c.lasers[i].vert_correction_rad, d.lasers[i].vert_correction_rad, 1e-12) << i;
    EXPECT_EQ(c.lasers[i].rot_correction_rad, 0.0);
    EXPECT_EQ(c.lasers[i].dist_correction_m, 0.0);
  }
}

TEST(VelodyneCalibration, OffsetsMoveThePoint) {
  const auto file = write_temp("calib.yaml", lasers_yaml(0.1, 0.02, 0.03, 0.05));
  Vlp16DecoderOptions options;
  options.calibration = Vlp16Calibration::load_yaml(file);
  EXPECT_NEAR(options.calibration.lasers[0].rot_correction_rad, 0.1, 1e-9);
  std::array<FiringSequence, 24> seq{};
  for (auto& s : seq) s.azimuth_deg = 30.0;
  seq[0].range_m[0] = 10.0f;
  std::vector<LidarPoint> pts;
  Vlp16Decoder(options).decode(encode_vlp16_packet(seq, 0), 0.0, pts);
  ASSERT_EQ(pts.size(), 1u);
  // velodyne_pointcloud geometry: d = 10 + 0.05; azimuth 30 deg - 0.1 rad; beam origin offset by the
  // horizontal offset (perpendicular to the beam) and the vertical offset (along z).
  const double d = 10.05, el = -15 * std::numbers::pi / 180, az = 30 * std::numbers::pi / 180 - 0.1;
  const double xy = d * std::cos(el) - 0.02 * std::sin(el);
  EXPECT_NEAR(pts[0].distance, d, 1e-5);
  EXPECT_NEAR(pts[0].azimuth, az, 1e-6);
  EXPECT_NEAR(pts[0].x, xy * std::cos(az) + 0.03 * std::sin(az), 1e-5);
  EXPECT_NEAR(pts[0].y, -xy * std::sin(az) + 0.03 * std::cos(az), 1e-5);
  EXPECT_NEAR(pts[0].z, d * std::sin(el) + 0.02 * std::cos(el), 1e-5);
  std::filesystem::remove(file);
}

TEST(VelodyneCalibration, BadFilesNameTheFile) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"short.yaml", "lasers:\n  - {laser_id: 0, vert_correction: 0.1}\n"},
      {"model.yaml",
       [] {
         std::string s = lasers_yaml(0, 0, 0, 0);
         s.replace(s.find("num_lasers: 16"), 14, "num_lasers: 32");
         return s;
       }()},
      {"degrees.yaml",
       [] {
         std::string s = lasers_yaml(0, 0, 0, 0);
         s.replace(s.find("vert_correction: -0.2"), 21, "vert_correction: -15.0");
         return s;
       }()},
      {"syntax.yaml", "lasers: [ {laser_id: 0\n"},
      // Not finite: a NaN elevation passed the "degrees?" check, a NaN offset went into every point.
      {"nan_vert.yaml",
       [] {
         std::string s = lasers_yaml(0, 0, 0, 0);
         const auto at = s.find("vert_correction: -0.2");
         s.replace(at, s.find_first_of(",}", at) - at, "vert_correction: .nan");
         return s;
       }()},
      {"nan_offset.yaml", lasers_yaml(0, std::numeric_limits<double>::quiet_NaN(), 0, 0)},
      {"inf_resolution.yaml",
       [] {
         std::string s = lasers_yaml(0, 0, 0, 0);
         s.replace(s.find("distance_resolution: 0.002"), 26, "distance_resolution: .inf");
         return s;
       }()},
  };
  for (const auto& [name, text] : cases) {
    const auto file = write_temp(name, text);
    try {
      (void)Vlp16Calibration::load_yaml(file);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
    std::filesystem::remove(file);
  }
  EXPECT_THROW((void)Vlp16Calibration::load_yaml("/nonexistent/calib.yaml"), InputError);
  EXPECT_THROW((void)Vlp16Calibration::load_yaml("/dev/zero"), InputError);  // would hang reading
}

}  // namespace
}  // namespace perennial::sensor

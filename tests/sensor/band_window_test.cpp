// The decoder's per-laser range windows (the fast path of day decoding): only returns that can reach the
// occupancy vector's height band become points, and the occupancy vector must be the same as from every
// point. Checked on random ranges through a tilted mount with per-laser offsets, on a simulated drive of
// the parking lot, and the window bound itself by brute force over distances and azimuths.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"
#include "perennial/sensor/occupancy_vector_builder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_writer.hpp"
#include "perennial/simulation/simulator.hpp"

namespace perennial::sensor {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A mount tilted far more than a real one (3 deg roll, -4 deg pitch) so the window's tilt term matters.
Eigen::Isometry3d tilted_mount() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.3 * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(-4.0 * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(3.0 * kDeg, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.5, 0.1, 1.85);
  return T;
}

// Factory elevations with the kinds of per-laser corrections real calibration files carry.
Vlp16Calibration offset_calibration() {
  Vlp16Calibration c = Vlp16Calibration::factory_default();
  for (std::size_t l = 0; l < c.lasers.size(); ++l) {
    c.lasers[l].rot_correction_rad = 0.01 * (static_cast<double>(l % 5) - 2.0);
    c.lasers[l].dist_correction_m = 0.012 * (static_cast<double>(l % 3) - 1.0);
    c.lasers[l].vert_offset_m = 0.011 * (static_cast<double>(l % 4) - 1.5);
    c.lasers[l].horiz_offset_m = l % 2 == 0 ? 0.026 : -0.026;
  }
  return c;
}

OccupancyVectorOptions band_options() {
  OccupancyVectorOptions o;
  o.max_range_m = 40.0;
  o.ego_min_x_m = -0.9;
  o.ego_max_x_m = 3.6;
  o.ego_half_width_m = 1.1;
  return o;
}

Pose2 turning(double t) { return {4.0 * (t - 1000.0), 0.3 * (t - 1000.0), 0.25 * (t - 1000.0)}; }

// Occupancy vectors of every revolution, equal point for point (the same arithmetic on the same returns).
void expect_same_vectors(const std::vector<LidarRevolution>& all,
                         const std::vector<LidarRevolution>& windowed, const OccupancyVectorBuilder& builder,
                         const PlanarPoseAt& pose_at) {
  ASSERT_EQ(all.size(), windowed.size());
  std::size_t band_points = 0, all_points = 0, kept_points = 0;
  for (std::size_t r = 0; r < all.size(); ++r) {
    SCOPED_TRACE("revolution " + std::to_string(r));
    EXPECT_EQ(windowed[r].returns, all[r].points.size());  // every return counted, point or not
    EXPECT_EQ(windowed[r].returns, all[r].returns);
    EXPECT_EQ(builder.reference_time(windowed[r]), builder.reference_time(all[r]));
    const OccupancyVector a = builder.build(all[r], pose_at);
    const OccupancyVector b = builder.build(windowed[r], pose_at);
    EXPECT_EQ(a.stamp, b.stamp);
    ASSERT_EQ(a.points.size(), b.points.size());
    ASSERT_EQ(a.free_from.size(), b.free_from.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) {
      ASSERT_EQ(a.points[i].x, b.points[i].x) << i;
      ASSERT_EQ(a.points[i].y, b.points[i].y) << i;
      ASSERT_EQ(a.free_from[i], b.free_from[i]) << i;
    }
    band_points += a.points.size();
    all_points += all[r].points.size();
    kept_points += windowed[r].points.size();
  }
  EXPECT_GT(band_points, 0u);
  EXPECT_GE(kept_points, band_points);
  // The point of the windows: most returns (ground, sky-facing beams, far returns) make no point.
  EXPECT_LT(static_cast<double>(kept_points), 0.5 * static_cast<double>(all_points));
}

TEST(BandWindows, SameOccupancyVectorsOnRandomRangesThroughATiltedMount) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("perennial_band_windows_" + std::to_string(::getpid()) + ".pcap");
  {
    // Three revolutions at 10 Hz; every laser returns at a random distance (log-uniform 0.2 .. 140 m, so
    // every beam crosses the band edges, the range limits and the no-return cases), a few no returns.
    Vlp16PcapWriter writer(file);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> log_range(std::log(0.2), std::log(140.0));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double step_deg = 360.0 * 10.0 * vlp16::kSequencePeriod_s;
    for (int s = 0; s < 3 * 1809 + 400; ++s) {
      std::array<float, 16> range{};
      std::array<std::uint8_t, 16> intensity{};
      for (int l = 0; l < 16; ++l) {
        range[l] = u(rng) < 0.05 ? 0.0f : static_cast<float>(std::exp(log_range(rng)));
        intensity[l] = static_cast<std::uint8_t>(l * 9);
      }
      writer.add_firing_sequence(1000.0 + s * vlp16::kSequencePeriod_s, std::fmod(step_deg * s, 360.0), range,
                                 intensity);
    }
  }
  const Eigen::Isometry3d T = tilted_mount();
  const OccupancyVectorOptions ov = band_options();
  Vlp16PcapOptions plain;
  plain.decoder.calibration = offset_calibration();
  Vlp16PcapOptions fast = plain;
  fast.decoder.laser_windows = band_range_windows(plain.decoder.calibration, ov, T);
  const auto all = read_vlp16_pcap(file, plain);
  const auto windowed = read_vlp16_pcap(file, fast);
  std::filesystem::remove(file);
  ASSERT_GE(all.size(), 4u);
  expect_same_vectors(all, windowed, OccupancyVectorBuilder(ov, T), turning);
  for (std::size_t r = 0; r < all.size(); ++r) {  // and the points kept are the plain ones, bit for bit
    std::size_t j = 0;
    for (const LidarPoint& p : windowed[r].points) {
      while (j < all[r].points.size() && all[r].points[j].time < p.time) ++j;
      while (j < all[r].points.size() &&
             (all[r].points[j].laser_id != p.laser_id || all[r].points[j].time != p.time))
        ++j;
      ASSERT_LT(j, all[r].points.size());
      EXPECT_EQ(all[r].points[j].x, p.x);
      EXPECT_EQ(all[r].points[j].y, p.y);
      EXPECT_EQ(all[r].points[j].z, p.z);
      EXPECT_EQ(all[r].points[j].azimuth, p.azimuth);
    }
  }
}

TEST(BandWindows, SameOccupancyVectorsOnASimulatedDrive) {
  // The simulation is the heavy part (ray casting); the random-range test covers the same code under ASan.
  if (std::getenv("PERENNIAL_SANITIZED")) GTEST_SKIP() << "simulating a drive is slow under sanitizers";
  // The parking lot of the default world, 12 m of a day's drive (about 30 revolutions) with its own mount.
  const simulation::World world = simulation::default_world();
  simulation::SimulationOptions options;
  options.seed = 5;
  options.max_route_length_m = 12.0;
  const auto schedule = simulation::make_schedule(1, options.seed);
  const simulation::DayPlan plan = simulation::plan_day(world, schedule[0], options.seed);
  const auto dir =
      std::filesystem::temp_directory_path() / ("perennial_band_windows_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  (void)simulation::simulate_day(world, plan, options, dir);
  const DayDataset ds = load_day_dataset(dir);
  const Eigen::Isometry3d T = ds.T_car_lidar.isometry();
  OccupancyVectorOptions ov = band_options();
  ov.ego_min_x_m = -ds.vehicle.rear_overhang_m - 0.2;
  ov.ego_max_x_m = ds.vehicle.length_m - ds.vehicle.rear_overhang_m + 0.2;
  ov.ego_half_width_m = 0.5 * ds.vehicle.width_m + 0.2;
  Vlp16PcapOptions fast;
  fast.decoder.laser_windows = band_range_windows(fast.decoder.calibration, ov, T);
  const auto all = read_vlp16_pcap(ds.files.lidar_pcap);
  const auto windowed = read_vlp16_pcap(ds.files.lidar_pcap, fast);
  std::filesystem::remove_all(dir);
  ASSERT_GE(all.size(), 10u);
  const double t0 = ds.start_time_unix_s;
  expect_same_vectors(all, windowed, OccupancyVectorBuilder(ov, T), [t0](double t) {
    return Pose2{3.0 * (t - t0), 0.0, 0.1 * (t - t0)};
  });
}

TEST(BandWindows, BoundHoldsForEveryDistanceAndAzimuth) {
  // Brute force: a return at any distance and azimuth whose car-frame point is in the band, inside the
  // range limits and outside the body box must lie inside the window of its laser and azimuth sector.
  const Vlp16Calibration cal = offset_calibration();
  const OccupancyVectorOptions ov = band_options();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> azimuth(0.0, 2.0 * std::numbers::pi);
  std::vector<int> reachable;  // lasers with a window not empty in some sector, per mount
  std::size_t kept = 0, dropped_by_box = 0;
  for (const Eigen::Isometry3d& T :
       {Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.0, 1.85)), tilted_mount()}) {
    const LaserRangeWindows windows = band_range_windows(cal, ov, T, 0.0, 360);
    ASSERT_EQ(windows.sectors, 360);
    ASSERT_EQ(windows.windows.size(), 16u * 360u);
    reachable.push_back(0);
    for (std::size_t l = 0; l < 16; ++l) {
      const LaserCorrection& c = cal.lasers[l];
      const double se = std::sin(c.vert_correction_rad), ce = std::cos(c.vert_correction_rad);
      bool any = false;
      for (int k = 0; k < 360; ++k)
        any = any || windows.windows[l * 360 + k].min_m <= windows.windows[l * 360 + k].max_m;
      reachable.back() += any;
      for (double d = 0.3; d < 45.0; d += 0.01)
        for (int n = 0; n < 40; ++n) {
          const double a = azimuth(rng), ca = std::cos(a), sa = std::sin(a);
          const double xy = d * ce - c.vert_offset_m * se;  // the decoder's geometry
          const Eigen::Vector3d p(xy * ca + c.horiz_offset_m * sa, -xy * sa + c.horiz_offset_m * ca,
                                  d * se + c.vert_offset_m * ce);
          const Eigen::Vector3d q = T * p;
          if (q.z() < ov.min_height_m || q.z() > ov.max_height_m || d < ov.min_range_m || d > ov.max_range_m)
            continue;
          const auto k = std::min(static_cast<int>(a / (2.0 * std::numbers::pi / 360)), 359);
          const LaserRangeWindow& w = windows.windows[l * 360 + static_cast<std::size_t>(k)];
          if (q.x() > ov.ego_min_x_m && q.x() < ov.ego_max_x_m && std::abs(q.y()) < ov.ego_half_width_m) {
            dropped_by_box += d < w.min_m || d > w.max_m;  // the windows may drop these, need not
            continue;
          }
          ++kept;
          ASSERT_GE(d, w.min_m) << "laser " << l << " azimuth " << a;
          ASSERT_LE(d, w.max_m) << "laser " << l << " azimuth " << a;
        }
    }
  }
  EXPECT_GT(kept, 10000u);
  EXPECT_GT(dropped_by_box, 1000u);  // the box cuts the windows: returns from the body make no point
  // Not a vacuous bound: on a level mount the beams pointing up (+1 .. +15 deg from 1.85 m) never reach
  // the band; a 5 deg tilt brings the +1 and +3 deg beams down into it on one side, not the steeper ones.
  EXPECT_EQ(reachable[0], 8);
  EXPECT_GE(reachable[1], 10);
  EXPECT_LE(reachable[1], 11);
  // Without a body box: the lowest beam (-15 deg) from 1.85 m meets the band between about 0.5 and 5.4 m.
  OccupancyVectorOptions no_box = ov;
  no_box.ego_max_x_m = no_box.ego_min_x_m;
  no_box.min_range_m = 0.3;  // under the band's reach, so the band sets the window's start
  const auto level = band_range_windows(Vlp16Calibration::factory_default(), no_box,
                                        Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.0, 1.85)), 0.0, 1);
  ASSERT_EQ(level.windows.size(), 16u);
  EXPECT_NEAR(level.windows[0].min_m, (1.85 - 1.7) / std::sin(15 * kDeg), 1e-9);
  EXPECT_NEAR(level.windows[0].max_m, (1.85 - 0.5) / std::sin(15 * kDeg), 1e-9);
  EXPECT_GT(level.windows[1].min_m, level.windows[1].max_m);  // +1 deg: never
  EXPECT_THROW((void)band_range_windows(cal, ov, tilted_mount(), -1.0), OptionsError);
  EXPECT_THROW((void)band_range_windows(cal, ov, tilted_mount(), 0.05, 0), OptionsError);
  Vlp16DecoderOptions bad;
  bad.laser_windows = LaserRangeWindows{4, std::vector<LaserRangeWindow>(16)};  // 16 x 4 needed
  EXPECT_THROW(Vlp16Decoder{bad}, OptionsError);
}

}  // namespace
}  // namespace perennial::sensor

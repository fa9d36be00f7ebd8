// The simulated pcap read back through the project's VLP-16 reader: with T_car_lidar and the true pose,
// the decoded points must land on the simulated scene (ground at z = 0, band points on cars and
// structures). This pins the frame and timing conventions shared by the simulator and the decoder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "../map/test_map_dir.hpp"
#include "perennial/sensor/dataset/csv_io.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"
#include "perennial/simulation/simulator.hpp"
#include "perennial/simulation/truth.hpp"

namespace perennial::simulation {
namespace {

sensor::TruePose pose_at(const std::vector<sensor::TruePose>& poses, double t) {
  const auto it = std::lower_bound(poses.begin(), poses.end(), t,
                                   [](const sensor::TruePose& p, double s) { return p.stamp < s; });
  if (it == poses.begin()) return poses.front();
  if (it == poses.end()) return poses.back();
  const sensor::TruePose& b = *it;
  const sensor::TruePose& a = *(it - 1);
  const double u = (t - a.stamp) / (b.stamp - a.stamp);
  auto lerp = [u](double p, double q) { return p + u * (q - p); };
  return {t,
          lerp(a.x, b.x),
          lerp(a.y, b.y),
          lerp(a.z, b.z),
          lerp(a.roll, b.roll),
          lerp(a.pitch, b.pitch),
          a.yaw + u * normalize_angle(b.yaw - a.yaw)};
}

TEST(SimLidarDecode, DecodedPointsLandOnTheSimulatedScene) {
  const World world = default_world();
  SimulationOptions options;
  options.seed = 21;
  options.max_route_length_m = 45.0;
  const auto schedule = make_schedule(2, options.seed);
  const DayPlan plan = plan_day(world, schedule[1], options.seed);
  testing::TempDir tmp("sim_decode");
  const auto dir = tmp.path / "d";
  std::filesystem::remove_all(dir);
  (void)simulate_day(world, plan, options, dir);
  const sensor::DayDataset ds = sensor::load_day_dataset(dir);
  const auto poses = sensor::read_true_pose_csv(*ds.files.true_pose);
  std::vector<Footprint> solids = structure_footprints(world, 0.0, 1.8);
  for (const Footprint& f : parked_vehicle_footprints(plan)) solids.push_back(f);
  const auto R_cl = rotation_rpy(ds.T_car_lidar.roll, ds.T_car_lidar.pitch, ds.T_car_lidar.yaw);
  auto inflated_contains = [](const Footprint& f, Vec2 p, double m) {
    if (f.circle) return std::hypot(p.x - f.center.x, p.y - f.center.y) <= f.radius + m;
    // Convex polygon grown by m: every edge's signed distance >= -m.
    for (std::size_t i = 0; i < f.polygon.size(); ++i) {
      const Vec2 a = f.polygon[i], b = f.polygon[(i + 1) % f.polygon.size()];
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      if (((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)) / len < -m) return false;
    }
    return true;
  };
  const MovingScene moving(world, plan.moving, 0);
  sensor::Vlp16PcapReader reader(ds.files.lidar_pcap);
  std::size_t ground = 0, ground_ok = 0, band = 0, band_ok = 0, ego = 0, revolutions = 0;
  while (auto rev = reader.next()) {
    ++revolutions;
    for (std::size_t i = 0; i < rev->points.size(); i += 3) {
      const sensor::LidarPoint& pt = rev->points[i];
      ASSERT_GE(pt.time, ds.start_time_unix_s - 1e-3);
      const Vec3 pc{R_cl[0] * pt.x + R_cl[1] * pt.y + R_cl[2] * pt.z + ds.T_car_lidar.x,
                    R_cl[3] * pt.x + R_cl[4] * pt.y + R_cl[5] * pt.z + ds.T_car_lidar.y,
                    R_cl[6] * pt.x + R_cl[7] * pt.y + R_cl[8] * pt.z + ds.T_car_lidar.z};
      if (pc.x > -0.8 && pc.x < 3.6 && std::abs(pc.y) < 1.0 && pc.z < 1.7) {
        ++ego;  // the car's own body
        continue;
      }
      const sensor::TruePose T = pose_at(poses, pt.time);
      const auto R = rotation_rpy(T.roll, T.pitch, T.yaw);
      const Vec3 pw{T.x + R[0] * pc.x + R[1] * pc.y + R[2] * pc.z,
                    T.y + R[3] * pc.x + R[4] * pc.y + R[5] * pc.z,
                    T.z + R[6] * pc.x + R[7] * pc.y + R[8] * pc.z};
      if (pw.z < 0.12) {
        ++ground;
        // Nothing but the ground and the kerbs (14 cm) is this low: |z| is noise and pose interpolation only.
        ground_ok += std::abs(pw.z) < 0.08 || (pw.z > 0.0 && pw.z < 0.145);
      } else if (pw.z > 0.5 && pw.z < 1.7) {
        ++band;
        bool on = false;
        for (const Footprint& f : solids)
          if (inflated_contains(f, {pw.x, pw.y}, 0.08)) {
            on = true;
            break;
          }
        for (std::size_t m = 0; !on && m < moving.size(); ++m) {
          const auto pl = moving.pose_at(m, pt.time - ds.start_time_unix_s);
          on = std::hypot(pl.center.x - pw.x, pl.center.y - pw.y) < moving.bounding_radius(m) + 0.1;
        }
        band_ok += on;
      }
    }
  }
  EXPECT_GT(revolutions, 100u);
  EXPECT_GT(ego, 0u);
  ASSERT_GT(ground, 10000u);
  ASSERT_GT(band, 5000u);
  EXPECT_GT(static_cast<double>(ground_ok) / static_cast<double>(ground), 0.995);
  EXPECT_GT(static_cast<double>(band_ok) / static_cast<double>(band), 0.995);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace perennial::simulation

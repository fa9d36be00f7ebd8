#include "perennial/simulation/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "../map/test_map_dir.hpp"
#include "perennial/core/error.hpp"
#include "perennial/simulation/day_plan.hpp"
#include "perennial/simulation/truth.hpp"
#include "perennial/simulation/world_io.hpp"

namespace perennial::simulation {
namespace {

std::map<StructureKind, int> count_kinds(const World& w) {
  std::map<StructureKind, int> n;
  for (const Structure& s : w.structures) ++n[s.kind];
  return n;
}

/// Separating-axis overlap of two oriented rectangles given as corner lists (counter-clockwise).
bool polygons_overlap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  for (const auto* poly : {&a, &b})
    for (std::size_t i = 0; i < poly->size(); ++i) {
      const Vec2 p = (*poly)[i], q = (*poly)[(i + 1) % poly->size()];
      const Vec2 axis{-(q.y - p.y), q.x - p.x};
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (const Vec2& v : a)
        amin = std::min(amin, v.x * axis.x + v.y * axis.y),
        amax = std::max(amax, v.x * axis.x + v.y * axis.y);
      for (const Vec2& v : b)
        bmin = std::min(bmin, v.x * axis.x + v.y * axis.y),
        bmax = std::max(bmax, v.x * axis.x + v.y * axis.y);
      if (amax < bmin || bmax < amin) return false;
    }
  return true;
}

double distance_to_polygon(Vec2 c, const std::vector<Vec2>& poly) {
  double best = 1e18;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 p = poly[i], q = poly[(i + 1) % poly.size()];
    const double dx = q.x - p.x, dy = q.y - p.y;
    const double u = std::clamp(((c.x - p.x) * dx + (c.y - p.y) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
    best = std::min(best, std::hypot(c.x - p.x - u * dx, c.y - p.y - u * dy));
  }
  return best;
}

TEST(SimWorld, DefaultLotHasThePaperSiteElements) {
  const World w = default_world();
  EXPECT_GE(w.spaces.size(), 150u);
  int central = 0;
  double x_min = 1e9, x_max = -1e9;
  for (const ParkingSpace& s : w.spaces) {
    EXPECT_DOUBLE_EQ(s.length, 5.0);
    EXPECT_DOUBLE_EQ(s.width, 2.5);
    if (s.area == "A") {
      ++central;
      x_min = std::min(x_min, s.center.x), x_max = std::max(x_max, s.center.x);
    }
  }
  EXPECT_GE(central, 80);
  EXPECT_GE(x_max - x_min, 100.0) << "the central alley's rows span at least 100 m";
  const auto n = count_kinds(w);
  EXPECT_GE(n.at(StructureKind::kBuilding), 4);
  EXPECT_GE(n.at(StructureKind::kTreeTrunk), 15);
  EXPECT_EQ(n.at(StructureKind::kCanopy), n.at(StructureKind::kTreeTrunk));
  EXPECT_GE(n.at(StructureKind::kStreetLight), 8);
  EXPECT_GE(n.at(StructureKind::kPost), 6);
  EXPECT_GE(n.at(StructureKind::kKerb), 4);
  EXPECT_GE(n.at(StructureKind::kBush), 5);
  int tall_bushes = 0;
  for (const Structure& s : w.structures) {
    if (s.kind == StructureKind::kCanopy) {
      EXPECT_GT(std::get<EllipsoidShape>(s.shapes.front()).z_min, 1.7) << s.id << " canopy above the band";
    }
    if (s.kind == StructureKind::kBush) {
      const double h = std::get<BoxShape>(s.shapes.front()).z_max;
      EXPECT_LT(h, 1.6);
      tall_bushes += h > 1.0;
    }
    const bool mask = s.kind == StructureKind::kBuilding || s.kind == StructureKind::kTreeTrunk ||
                      s.kind == StructureKind::kStreetLight || s.kind == StructureKind::kPost;
    EXPECT_EQ(s.fixed, mask) << s.id;
  }
  EXPECT_GE(tall_bushes, 1);
  EXPECT_NO_THROW(validate_world(w));
}

TEST(SimWorld, TrunksAreCloseToParkedCars) {
  const World w = default_world();
  int close = 0;
  for (const Structure& s : w.structures) {
    if (s.kind != StructureKind::kTreeTrunk) continue;
    const auto& c = std::get<CylinderShape>(s.shapes.front());
    for (const ParkingSpace& sp : w.spaces)
      if (std::hypot(sp.center.x - c.center.x, sp.center.y - c.center.y) < 5.0) {
        ++close;
        break;
      }
  }
  EXPECT_GE(close, 15);
}

TEST(SimWorld, YamlRoundTripKeepsEverything) {
  const World w = default_world();
  testing::TempDir tmp("world_yaml");
  const auto dir = tmp.path / "w";
  std::filesystem::create_directories(dir);
  write_world_yaml(w, dir / "world.yaml");
  const World b = read_world_yaml(dir / "world.yaml");
  ASSERT_EQ(b.spaces.size(), w.spaces.size());
  ASSERT_EQ(b.structures.size(), w.structures.size());
  ASSERT_EQ(b.route.waypoints.size(), w.route.waypoints.size());
  ASSERT_EQ(b.moving_paths.size(), w.moving_paths.size());
  EXPECT_EQ(b.spaces[17].id, w.spaces[17].id);
  EXPECT_NEAR(b.spaces[17].center.x, w.spaces[17].center.x, 1e-6);
  EXPECT_NEAR(b.spaces[17].yaw, w.spaces[17].yaw, 1e-9);
  for (std::size_t i = 0; i < w.structures.size(); ++i) {
    EXPECT_EQ(b.structures[i].kind, w.structures[i].kind);
    EXPECT_EQ(b.structures[i].fixed, w.structures[i].fixed);
    EXPECT_EQ(b.structures[i].shapes.size(), w.structures[i].shapes.size());
  }
  EXPECT_NEAR(b.origin.latitude_deg, w.origin.latitude_deg, 1e-9);
  EXPECT_EQ(b.route.stops.size(), w.route.stops.size());
  write_fixed_structures_geojson(w, dir / "fixed.geojson");
  std::ifstream in(dir / "fixed.geojson");
  const std::string js((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(js.find("\"FeatureCollection\""), std::string::npos);
  EXPECT_NE(js.find("\"Polygon\""), std::string::npos);
  EXPECT_NE(js.find("\"radius_m\""), std::string::npos);
  EXPECT_NE(js.find("[-1.5"), std::string::npos) << "coordinates are lon, lat";
  std::filesystem::remove_all(dir);
}

TEST(SimWorld, UserWorldWithRowsAndBadEntries) {
  testing::TempDir tmp("world_user");
  const auto dir = tmp.path / "w";
  std::filesystem::create_directories(dir);
  const auto good = dir / "good.yaml";
  std::ofstream(good)
      << "format: perennial-world\nversion: 1\n"
         "route:\n  waypoints: [[0, 0], [50, 0], [50, 20]]\n"
         "parking_rows:\n  - {area: A, first_center: [5, 4], direction_deg: 0, count: 10, yaw_deg: 90}\n"
         "structures:\n  - kind: tree_trunk\n    shapes: [{type: cylinder, center: [10, 9], radius_m: 0.2, "
         "z_max_m: 3}]\n";
  const World w = read_world_yaml(good);
  EXPECT_EQ(w.spaces.size(), 10u);
  EXPECT_NEAR(w.spaces[9].center.x, 27.5, 1e-9);
  ASSERT_EQ(w.structures.size(), 1u);
  EXPECT_TRUE(w.structures[0].fixed) << "trunks are fixed by default";
  const auto bad = dir / "bad.yaml";
  std::ofstream(bad) << "format: perennial-world\nversion: 1\nroute:\n  waypoints: [[0, 0], [50, 0]]\n"
                        "structures:\n  - kind: building\n    shapes:\n      - {type: pyramid, center: [0, "
                        "0], z_max_m: 3}\n";
  try {
    (void)read_world_yaml(bad);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:8: unknown shape type 'pyramid'"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(SimPlan, VehiclesWithinSizeRangesInsideSpacesWithoutOverlap) {
  const World w = default_world();
  const auto schedule = make_schedule(6, 42);
  std::vector<Footprint> trunks;
  for (const Footprint& f : structure_footprints(w, 0.0, 1.7))
    trunks.push_back(f);  // all but canopies and lamp heads
  for (const DaySchedule& s : schedule) {
    const DayPlan plan = plan_day(w, s, 42);
    EXPECT_NEAR(plan.occupancy_share(), s.occupancy, 0.01);
    const auto fps = parked_vehicle_footprints(plan);
    for (const ParkedVehicle& v : plan.parked) {
      const VehicleBody& b = v.body;
      if (b.cls == VehicleClass::kCar) {
        EXPECT_GE(b.length, 4.0);
        EXPECT_LE(b.length, 4.8);
        EXPECT_GE(b.width, 1.7);
        EXPECT_LE(b.width, 1.9);
        EXPECT_GE(b.height, 1.4);
        EXPECT_LE(b.height, 1.7);
      } else {
        EXPECT_LE(b.length, 4.9);
        EXPECT_GE(b.height, 1.8);
      }
    }
    for (std::size_t i = 0; i < fps.size(); ++i) {
      for (std::size_t j = i + 1; j < fps.size(); ++j) {
        if (std::hypot(fps[i].center.x - fps[j].center.x, fps[i].center.y - fps[j].center.y) < 6.0) {
          EXPECT_FALSE(polygons_overlap(fps[i].polygon, fps[j].polygon)) << fps[i].id << " vs " << fps[j].id;
        }
      }
      for (const Footprint& t : trunks)
        if (t.circle) {
          EXPECT_GT(distance_to_polygon(t.center, fps[i].polygon), t.radius) << fps[i].id << " vs " << t.id;
        } else {
          EXPECT_FALSE(polygons_overlap(t.polygon, fps[i].polygon)) << fps[i].id << " vs " << t.id;
        }
    }
  }
}

TEST(SimPlan, ReproducibleWithTheSeedAndNewEveryDay) {
  const World w = default_world();
  const auto s1 = make_schedule(3, 5), s2 = make_schedule(3, 5), s3 = make_schedule(3, 6);
  EXPECT_EQ(s1[2].minute_of_day, s2[2].minute_of_day);
  EXPECT_DOUBLE_EQ(s1[2].occupancy, s2[2].occupancy);
  const DayPlan a = plan_day(w, s1[1], 5), b = plan_day(w, s2[1], 5), c = plan_day(w, s3[1], 6);
  ASSERT_EQ(a.parked.size(), b.parked.size());
  for (std::size_t i = 0; i < a.parked.size(); ++i) {
    EXPECT_EQ(a.parked[i].space_id, b.parked[i].space_id);
    EXPECT_DOUBLE_EQ(a.parked[i].body.center.x, b.parked[i].body.center.x);
    EXPECT_DOUBLE_EQ(a.parked[i].body.yaw, b.parked[i].body.yaw);
  }
  ASSERT_EQ(a.moving.size(), b.moving.size());
  bool differs = c.parked.size() != a.parked.size();
  for (std::size_t i = 0; !differs && i < a.parked.size(); ++i)
    differs = a.parked[i].space_id != c.parked[i].space_id;
  EXPECT_TRUE(differs) << "another seed parks other cars";
  // Two days of the same campaign with the same occupancy still differ in placement.
  DaySchedule d2 = s1[1], d3 = s1[1];
  d3.day = d2.day + 1;
  const DayPlan p2 = plan_day(w, d2, 5), p3 = plan_day(w, d3, 5);
  int same = 0;
  for (std::size_t i = 0; i < std::min(p2.parked.size(), p3.parked.size()); ++i)
    same += p2.parked[i].space_id == p3.parked[i].space_id &&
            p2.parked[i].body.center.x == p3.parked[i].body.center.x;
  EXPECT_EQ(same, 0);
}

TEST(SimSchedule, FromAlmostEmptyToSeveralFullDays) {
  const auto s = make_schedule(23, 1);
  ASSERT_EQ(s.size(), 23u);
  EXPECT_LT(s[0].occupancy, 0.1) << "day 1 (the first map) is almost empty";
  EXPECT_LT(s[0].minute_of_day, 8 * 60);
  int full = 0, low = 0, medium = 0;
  for (const DaySchedule& d : s) {
    full += d.occupancy >= 0.9;
    low += d.occupancy < 0.45;
    medium += d.occupancy >= 0.45 && d.occupancy < 0.8;
  }
  EXPECT_GE(full, 6);
  EXPECT_GE(low, 3);
  EXPECT_GE(medium, 3);
  for (std::size_t i = 1; i < s.size(); ++i) EXPECT_GT(s[i].start_unix_s(), s[i - 1].start_unix_s() + 3600.0);
  // 2021-04-06 08:00 CEST = 06:00 UTC.
  DaySchedule d;
  d.minute_of_day = 8 * 60;
  EXPECT_DOUBLE_EQ(d.start_unix_s(), 1617688800.0);
  EXPECT_EQ(d.local_time_iso(), "2021-04-06T08:00:00+02:00");
  EXPECT_EQ(s[4].day_of_month, 12) << "weekends are skipped (Sat 10, Sun 11 April 2021)";
}

TEST(SimTruth, FixedFootprintsAreTheMaskStructures) {
  const World w = default_world();
  const auto fixed = fixed_structure_footprints(w);
  int circles = 0, polys = 0;
  for (const Footprint& f : fixed) {
    EXPECT_TRUE(f.kind == "building" || f.kind == "tree_trunk" || f.kind == "street_light" ||
                f.kind == "post")
        << f.kind;
    (f.circle ? circles : polys)++;
  }
  EXPECT_GE(polys, 4);
  EXPECT_GE(circles, 30);
  const Footprint& any = fixed.front();
  EXPECT_TRUE(any.contains(any.center));
  EXPECT_FALSE(any.contains({any.center.x + 500.0, any.center.y}));
}

}  // namespace
}  // namespace perennial::simulation

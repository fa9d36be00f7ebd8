// The world file is checked (issue 17): every unknown or duplicated key, an origin off the globe, ids used
// twice, obstacles on the route or over the spaces, a route through the spaces and stops past the route's
// end stop the reader with "<file>:<line>: <what>".
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "../map/test_map_dir.hpp"
#include "perennial/core/error.hpp"
#include "perennial/simulation/world.hpp"
#include "perennial/simulation/world_io.hpp"

namespace perennial::simulation {
namespace {

// A small valid world; the line numbers are those of the file.
const char* const kBase =
    "format: perennial-world\n"                                                            // 1
    "version: 1\n"                                                                         // 2
    "origin: {latitude_deg: 47.2, longitude_deg: -1.5, altitude_m: 40}\n"                  // 3
    "route:\n"                                                                             // 4
    "  waypoints: [[0, 0], [60, 0], [60, 30]]\n"                                           // 5
    "  stops: [{s_m: 30, duration_s: 2}]\n"                                                // 6
    "parking_rows:\n"                                                                      // 7
    "  - {area: A, first_center: [5, 4], direction_deg: 0, count: 4, yaw_deg: 90}\n"       // 8
    "parking_spaces:\n"                                                                    // 9
    "  - {id: B-001, area: B, center: [20, -4], yaw_deg: -90}\n"                           // 10
    "structures:\n"                                                                        // 11
    "  - id: b1\n"                                                                         // 12
    "    kind: building\n"                                                                 // 13
    "    shapes: [{type: box, center: [30, 20], length_m: 10, width_m: 5, z_max_m: 6}]\n"  // 14
    "  - kind: tree_trunk\n"                                                               // 15
    "    shapes:\n"                                                                        // 16
    "      - {type: cylinder, center: [12, 8], radius_m: 0.2, z_max_m: 3}\n"               // 17
    "      - {type: ellipsoid, center: [12, 6], radius_m: 3, z_min_m: 2.6, z_max_m: 6}\n"  // 18
    "moving_paths:\n"                                                                      // 19
    "  - {id: walk-1, kind: pedestrian, points: [[0, 12], [50, 12]]}\n";                   // 20

class WorldChecks : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("perennial_world_checks_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// Writes `text` to w.yaml and reads it.
  World read(const std::string& text) {
    std::ofstream(dir_ / "w.yaml") << text;
    return read_world_yaml(dir_ / "w.yaml");
  }
  /// The base world with line `line` (1-based) replaced by `replacement` (may hold several lines).
  static std::string edit(int line, const std::string& replacement) {
    std::string s = kBase, out;
    int n = 1;
    std::size_t pos = 0;
    while (pos < s.size()) {
      const std::size_t end = s.find('\n', pos);
      const std::string l = s.substr(pos, end - pos);
      out += (n == line ? replacement : l) + "\n";
      pos = end + 1;
      ++n;
    }
    return out;
  }
  /// Reading `text` must fail with "w.yaml:<line>: " followed by a message containing `what`.
  void expect_error(const std::string& text, int line, const std::string& what) {
    try {
      (void)read(text);
      ADD_FAILURE() << "expected an InputError containing '" << what << "'";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      const std::string where = "w.yaml:" + std::to_string(line) + ": ";
      EXPECT_NE(msg.find(where), std::string::npos) << "expected " << where << " in: " << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << "expected '" << what << "' in: " << msg;
    }
  }
  std::filesystem::path dir_;
};

TEST_F(WorldChecks, BaseWorldIsValid) {
  const World w = read(kBase);
  EXPECT_EQ(w.spaces.size(), 5u);
  EXPECT_EQ(w.structures.size(), 2u);
  EXPECT_EQ(w.route.stops.size(), 1u);
}

TEST_F(WorldChecks, UnknownTopLevelKey) {
  expect_error(edit(7, "parking_row:"), 7, "unknown key 'parking_row' in the world file");
}

TEST_F(WorldChecks, UnknownRouteKey) {
  expect_error(edit(6, "  cruise_speed: 3"), 6, "unknown key 'cruise_speed' in route");
}

TEST_F(WorldChecks, UnknownParkingRowKey) {
  expect_error(
      edit(8, "  - {area: A, first_center: [5, 4], direction_deg: 0, count: 4, yaw_deg: 90, pich_m: 3}"), 8,
      "unknown key 'pich_m' in a parking row");
}

// Found reading the parser next to fuzz_world_yaml: a row count is bounded before its spaces are made.
TEST_F(WorldChecks, ParkingRowCountIsBounded) {
  expect_error(
      edit(8, "  - {area: A, first_center: [5, 4], direction_deg: 0, count: 2000000000, yaw_deg: 90}"), 8,
      "'count' must be in 1..1000");
}

TEST_F(WorldChecks, UnknownKeysInEveryOtherMap) {
  expect_error(edit(3, "origin: {latitude_deg: 47.2, longitude_deg: -1.5, altitude_m: 40, alt: 3}"), 3,
               "unknown key 'alt' in origin");
  expect_error(edit(6, "  stops: [{s_m: 30, duration: 2}]"), 6, "unknown key 'duration' in a route stop");
  expect_error(edit(10, "  - {id: B-001, area: B, center: [20, -4], yaw: -90}"), 10,
               "unknown key 'yaw' in a parking space");
  expect_error(edit(13, "    kind: building\n    colour: red"), 14, "unknown key 'colour' in a structure");
  expect_error(edit(17, "      - {type: cylinder, center: [12, 8], radius_m: 0.2, z_max_m: 3, yaw_deg: 4}"),
               17, "unknown key 'yaw_deg' in a cylinder shape");
  expect_error(
      edit(14,
           "    shapes: [{type: box, center: [30, 20], length_m: 10, width_m: 5, z_max_m: 6, radius_m: 1}]"),
      14, "unknown key 'radius_m' in a box shape");
  expect_error(edit(20, "  - {id: walk-1, kind: pedestrian, points: [[0, 12], [50, 12]], speed_mps: 1}"), 20,
               "unknown key 'speed_mps' in a moving path");
}

TEST_F(WorldChecks, DuplicatedKey) {
  expect_error(edit(6, "  stops: [{s_m: 30, duration_s: 2}]\n  waypoints: [[0, 0], [10, 0]]"), 7,
               "duplicated key 'waypoints' in route (first at line 5)");
  expect_error(edit(10, "  - {id: B-001, area: B, center: [20, -4], yaw_deg: -90, yaw_deg: 90}"), 10,
               "duplicated key 'yaw_deg' in a parking space");
  expect_error(edit(2, "version: 1\nversion: 1"), 3, "duplicated key 'version' in the world file");
}

TEST_F(WorldChecks, OriginOffTheGlobe) {
  expect_error(edit(3, "origin: {latitude_deg: 95, longitude_deg: -1.5, altitude_m: 40}"), 3,
               "origin latitude_deg 95 is outside [-90, 90]");
  expect_error(edit(3, "origin: {latitude_deg: 47, longitude_deg: 181, altitude_m: 40}"), 3,
               "origin longitude_deg 181 is outside [-180, 180]");
  expect_error(edit(3, "origin: {latitude_deg: .nan, longitude_deg: 1, altitude_m: 40}"), 3,
               "'latitude_deg' is not finite");
}

TEST_F(WorldChecks, IdsUsedTwice) {
  // An explicit space with the id a row generated.
  expect_error(edit(10, "  - {id: A-002, area: B, center: [20, -4], yaw_deg: -90}"), 10,
               "id 'A-002' is used twice: this parking space and the parking space at line 8");
  // A structure with a space's id.
  expect_error(edit(12, "  - id: B-001"), 12,
               "id 'B-001' is used twice: this structure and the parking space at line 10");
  // A moving path with a structure's id.
  expect_error(edit(20, "  - {id: b1, kind: pedestrian, points: [[0, 12], [50, 12]]}"), 20,
               "id 'b1' is used twice: this moving path and the structure at line 12");
}

TEST_F(WorldChecks, BuildingOnTheRoute) {
  // The route runs along y = 0 then x = 60: a building whose edge is 0.5 m from the line.
  expect_error(edit(14, "    shapes: [{type: box, center: [30, 3], length_m: 10, width_m: 5, z_max_m: 6}]"),
               12, "structure 'b1' (building, box shape 1, from z = 0 m) is on the route");
  // A post (cylinder) on the second leg, still the structure's line.
  expect_error(edit(17, "      - {type: cylinder, center: [61, 20], radius_m: 0.2, z_max_m: 3}"), 15,
               "structure 'tree_trunk-002' (tree_trunk, cylinder shape 1, from z = 0 m) is on the route");
}

TEST_F(WorldChecks, HighShapesMayOverhangTheRoute) {
  // A canopy from 2.6 m over the road is fine; the same from 1.5 m is not.
  EXPECT_NO_THROW((void)read(
      edit(18, "      - {type: ellipsoid, center: [30, 1], radius_m: 3, z_min_m: 2.6, z_max_m: 6}")));
  expect_error(edit(18, "      - {type: ellipsoid, center: [30, 1], radius_m: 3, z_min_m: 1.5, z_max_m: 6}"),
               15, "ellipsoid shape 2, from z = 1.5 m) is on the route");
}

TEST_F(WorldChecks, StructureOverAParkingSpace) {
  expect_error(
      edit(14, "    shapes: [{type: box, center: [20, -7], length_m: 4, width_m: 2, z_max_m: 6}]"), 12,
      "structure 'b1' (building, box shape 1, from z = 0 m) is over parking space 'B-001' (line 10)");
  // A trunk inside a space of the row: the row's line is the space's.
  expect_error(edit(17, "      - {type: cylinder, center: [6, 5], radius_m: 0.2, z_max_m: 3}"), 15,
               "is over parking space 'A-001' (line 8)");
}

TEST_F(WorldChecks, RouteThroughAParkingSpace) {
  // Space B-001 moved onto the road (y = -2.6: its edge is 0.1 m from the route line).
  expect_error(edit(10, "  - {id: B-001, area: B, center: [20, -2.6], yaw_deg: -90}"), 10,
               "parking space 'B-001' is on the route: 0.10 m from the route line");
  // A row across the second leg.
  expect_error(edit(8, "  - {area: A, first_center: [55, 20], direction_deg: 0, count: 4, yaw_deg: 90}"), 8,
               "parking space 'A-002' is on the route");
}

TEST_F(WorldChecks, StopPastTheRouteEnd) {
  expect_error(edit(6, "  stops: [{s_m: 30, duration_s: 2}, {s_m: 95, duration_s: 2}]"), 6,
               "route stop at s_m = 95 is not on the route");
  expect_error(edit(6, "  stops:\n    - {s_m: 30, duration_s: 2}\n    - {s_m: -1, duration_s: 2}"), 8,
               "route stop at s_m = -1 is not on the route");
}

TEST_F(WorldChecks, OverlappingSpacesGiveTheLine) {
  expect_error(edit(10, "  - {id: B-001, area: B, center: [6, 5], yaw_deg: 90}"), 10,
               "parking spaces 'A-001' (line 8) and 'B-001' overlap");
}

TEST_F(WorldChecks, BadRouteGivesTheLine) {
  expect_error(edit(5, "  waypoints:\n    - [0, 0]\n    - [0, 0]\n    - [60, 30]"), 7,
               "route waypoints 1 and 2 coincide");
  expect_error(edit(5, "  waypoints: [[0, 0], [60, 0], [0, 0]]"), 5,
               "the route turns back on itself at waypoint 2");
}

TEST_F(WorldChecks, ListsMustBeLists) {
  expect_error(edit(6, "  stops: {s_m: 30, duration_s: 2}"), 6, "'stops' must be a list");
}

TEST(WorldChecksDefault, DefaultWorldPassesEveryCheck) {
  const World w = default_world();
  EXPECT_NO_THROW(check_world(w));
  testing::TempDir tmp("world_checks");
  const auto dir = tmp.path / "w";
  std::filesystem::create_directories(dir);
  write_world_yaml(w, dir / "world.yaml");
  EXPECT_NO_THROW((void)read_world_yaml(dir / "world.yaml"));
  std::filesystem::remove_all(dir);
}

TEST(WorldChecksDefault, ChecksWithoutASourceThrowOptionsError) {
  World w = default_world();
  w.origin.latitude_deg = 95.0;
  EXPECT_THROW(check_world(w), OptionsError);
  w = default_world();
  w.route.stops.push_back({1e4, 1.0});
  EXPECT_THROW(validate_world(w), OptionsError);
}

}  // namespace
}  // namespace perennial::simulation

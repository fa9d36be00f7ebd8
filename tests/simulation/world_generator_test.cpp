// Generated lots (issue 21): every seed gives a world the world-file reader accepts, written and read
// back; the same seed gives the same file; the shapes and ranges of the options are the ones drawn.
#include "perennial/simulation/world_generator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "../map/test_map_dir.hpp"
#include "perennial/core/error.hpp"
#include "perennial/simulation/route.hpp"
#include "perennial/simulation/world_io.hpp"

namespace perennial::simulation {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(WorldGenerator, ManySeedsPassTheReadersChecks) {
  const perennial::testing::TempDir dir("worldgen");
  std::set<std::string> shapes;
  std::set<std::size_t> space_counts;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    SCOPED_TRACE(seed);
    const World w = generate_world(seed);
    const auto file = dir.path / "w.yaml";
    write_world_yaml(w, file);
    World back;
    ASSERT_NO_THROW(back = read_world_yaml(file)) << slurp(file).substr(0, 200);
    EXPECT_EQ(back.spaces.size(), w.spaces.size());
    EXPECT_EQ(back.structures.size(), w.structures.size());
    EXPECT_GT(w.spaces.size(), 30u);
    EXPECT_GT(build_nominal_path(w.route).length(), 100.0);
    bool fixed_small = false;
    for (const Structure& s : w.structures) {
      fixed_small = fixed_small || s.kind == StructureKind::kPost || s.kind == StructureKind::kStreetLight;
    }
    EXPECT_TRUE(fixed_small);
    shapes.insert(w.name.find("(L,") != std::string::npos ? "L" : "rectangle");
    space_counts.insert(w.spaces.size());
  }
  EXPECT_EQ(shapes.size(), 2u);         // both shapes are drawn
  EXPECT_GT(space_counts.size(), 30u);  // and many different lots
}

TEST(WorldGenerator, SameSeedSameFileOtherSeedOtherFile) {
  const perennial::testing::TempDir dir("worldgen");
  write_world_yaml(generate_world(42), dir.path / "a.yaml");
  write_world_yaml(generate_world(42), dir.path / "b.yaml");
  write_world_yaml(generate_world(43), dir.path / "c.yaml");
  EXPECT_EQ(slurp(dir.path / "a.yaml"), slurp(dir.path / "b.yaml"));
  EXPECT_NE(slurp(dir.path / "a.yaml"), slurp(dir.path / "c.yaml"));
}

TEST(WorldGenerator, OptionsShapeTheLot) {
  WorldGeneratorOptions o;
  o.shape = "L";
  for (std::uint64_t seed = 0; seed < 20; ++seed)
    EXPECT_NE(generate_world(seed, o).name.find("(L,"), std::string::npos);
  o.shape = "rectangle";
  o.alleys = {3, 3};
  o.spaces_per_row = {20, 20};
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const World w = generate_world(seed, o);
    EXPECT_EQ(w.spaces.size(), 3u * 2u * 20u);
    for (const ParkingSpace& s : w.spaces) {
      EXPECT_GE(s.length, o.space_length_m.lo);
      EXPECT_LE(s.length, o.space_length_m.hi);
      EXPECT_GE(s.width, o.space_width_m.lo);
      EXPECT_LE(s.width, o.space_width_m.hi);
    }
  }
}

TEST(WorldGenerator, BadOptionsAreRefused) {
  WorldGeneratorOptions o;
  o.shape = "round";
  EXPECT_THROW(generate_world(1, o), OptionsError);
  o = {};
  o.space_length_m = {5.5, 4.8};
  EXPECT_THROW(generate_world(1, o), OptionsError);
  o = {};
  o.alley_width_m = {3.0, 4.0};  // the car's corridor would touch the spaces
  EXPECT_THROW(generate_world(1, o), OptionsError);
  o = {};
  o.shape = "L";
  o.alleys = {1, 1};
  EXPECT_THROW(generate_world(1, o), OptionsError);
}

}  // namespace
}  // namespace perennial::simulation

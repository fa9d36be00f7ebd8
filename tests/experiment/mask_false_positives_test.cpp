// What a mask's cells lie on (issue 21's precision question): one marked cell on each kind of thing.
#include "perennial/experiment/mask_false_positives.hpp"

#include <gtest/gtest.h>

#include "../map/test_map_dir.hpp"
#include "perennial/map/fixed_mask.hpp"

namespace perennial::experiment {
namespace {

using simulation::BoxShape;
using simulation::CylinderShape;
using simulation::StructureKind;

TEST(MaskFalsePositives, SaysWhatEachMaskCellLiesOn) {
  testing::TempDir dir("mask_explain");
  const map::TileStore store = map::TileStore::create(dir.path / "map", map::MapMetadata{});
  simulation::World world;
  world.structures.push_back({"post-1",
                              StructureKind::kPost,
                              true,
                              simulation::Material::kMetal,
                              {CylinderShape{{2.05, 2.05}, 0.06, 0.0, 2.4}}});
  world.structures.push_back({"hedge-1",
                              StructureKind::kWall,
                              false,
                              simulation::Material::kFoliage,
                              {BoxShape{{5.0, 5.0}, 0.0, 2.0, 1.0, 0.0, 1.5}}});
  std::vector<simulation::DayPlan> days(2);
  auto park = [](simulation::DayPlan& d, double x) {
    simulation::ParkedVehicle v;
    v.body.center = {x, 0.0};
    v.body.length = 1.0;
    v.body.width = 1.0;
    d.parked.push_back(v);
  };
  park(days[0], 10.05);
  park(days[1], 10.05);
  park(days[0], 15.05);  // parked there on one day of two
  std::vector<map::MaskShape> cells;
  for (const Vec2 p :
       {Vec2{2.05, 2.05}, Vec2{5.05, 5.05}, Vec2{10.05, 0.05}, Vec2{15.05, 0.05}, Vec2{20.05, 20.05}})
    cells.push_back({map::MaskShape::Kind::kDisc, {{p}}, 0.04});
  map::rasterize_mask(store, cells);
  const MaskCellBreakdown b = explain_mask(store, world, days);
  EXPECT_EQ(b.mask_cells, 5u);
  EXPECT_EQ(b.on_fixed, 1u);
  ASSERT_EQ(b.on_static.count("wall"), 1u);
  EXPECT_EQ(b.on_static.at("wall"), 1u);
  EXPECT_EQ(b.car_every_day, 1u);
  EXPECT_EQ(b.car_some_days, 1u);
  EXPECT_EQ(b.nothing, 1u);
  EXPECT_NEAR(b.precision(), 0.2, 1e-12);
  EXPECT_NE(describe(b).find("1 wall, 1 on a car parked every day, 1 on cars some days, 1 on nothing"),
            std::string::npos)
      << describe(b);
}

}  // namespace
}  // namespace perennial::experiment

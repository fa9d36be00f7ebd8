#pragma once
// Plausible parking lots drawn from a seed: a family of worlds nobody tuned the localizer for. A lot is a
// stack of driven alleys (x east), each with a row of spaces on both sides; back-to-back rows are
// separated by a strip (kerbs, trees, bushes, street lights) or touch. A rectangle has alleys of one
// length; an L has shorter upper alleys and a building in the notch. Side roads join the alleys; the
// route is a loop: in from the south, along every alley in turn (a serpentine), out by the north road
// and back south by an outer west road. Buildings stand around the lot, hedges and kerbs along its
// edges, posts at the row ends. Every range is in WorldGeneratorOptions (documented in
// docs/world-format.md, "Generated worlds"); the same seed and options give the same world.
#include <cstdint>
#include <string>

#include "perennial/simulation/world.hpp"

namespace perennial::simulation {

struct Range {
  double lo = 0.0, hi = 0.0;
};
struct IntRange {
  int lo = 0, hi = 0;
};

struct WorldGeneratorOptions {
  std::string shape = "any";  ///< rectangle, L, or any (L with probability l_shape_share)
  double l_shape_share = 0.5;
  IntRange alleys{1, 3};             ///< driven alleys (an L needs >= 2)
  IntRange spaces_per_row{16, 44};   ///< spaces of the long rows
  Range short_row_share{0.35, 0.7};  ///< L: upper rows' length against the long rows'
  Range space_length_m{4.8, 5.5};
  Range space_width_m{2.3, 2.7};
  Range alley_width_m{5.5, 7.0};          ///< between the fronts of the two rows
  Range strip_width_m{0.0, 3.0};          ///< between back-to-back rows (< 0.4 m: the rows touch, no kerb)
  Range side_road_clearance_m{5.0, 7.0};  ///< side road line to the first space, north road to the rows
  Range outer_road_gap_m{10.0, 14.0};     ///< west road to the outer (return) road
  Range tree_spacing_m{9.0, 16.0};        ///< along a strip of >= 1.5 m
  double tree_strip_share = 0.7;          ///< share of wide strips with trees
  double hedge_share = 0.6;               ///< share of outer row edges with a hedge (else kerb only)
  double street_light_spacing_m = 30.0;
  IntRange buildings{3, 6};  ///< around the lot (plus the notch building of an L)
  Range building_height_m{4.0, 14.0};
  Range building_depth_m{8.0, 20.0};
  Range building_setback_m{3.0, 10.0};  ///< from the nearest road line or row edge
  Range corner_radius_m{5.0, 7.0};
  Range cruise_speed_mps{4.0, 5.5};
  Range max_lateral_deviation_m{0.2, 0.35};
  IntRange stops{0, 2};
  void validate() const;  ///< throws OptionsError naming the bad range
};

/// A lot drawn from `seed`; passes check_world (it is checked before it is returned).
World generate_world(std::uint64_t seed, const WorldGeneratorOptions& options = {});

}  // namespace perennial::simulation

#pragma once
// A built map against known footprints (simulated worlds): how much of the fixed structures' outline the
// map marks occupied (recall), and how much of what it marks occupied is neither structure nor parked
// vehicle (spurious share: ghosts of moving objects, blur of a misplaced frame, noise).
//
// Structure cells = the cells the outline of each structure footprint passes through (the LiDAR sees
// surfaces, not the inside of a building). Two denominators:
//  - "observed": the outline cells the checked map itself observed (value != 50 in the 3x3 block around
//    them): a wall the route never faces is not a miss. But a cell next to a wall is often observed (a
//    ray freed it) although no beam of the 0.5-1.7 m height band ever ended on that part of the outline
//    (a wall lower than the band, the far side of a pillar, a face seen only edge-on), so this strict
//    recall counts cells no map could mark: the map built at the TRUE poses reaches only ~63 % of it.
//  - "observable" (with a reference map): the outline cells where a beam of the band ended within one
//    cell when the day is mapped at the true poses, i.e. the reference map (built from the same scans at
//    true_pose.csv, `build-map --poses`) marks a cell of the 3x3 block around them occupied. This is what
//    the drive could see; the built map's recall against it isolates the pose errors. By construction
//    the reference itself reaches 100 % within one cell on it, and its strict recall shows the share of
//    hits that land one cell off the outline (quantisation, beam footprint), the floor of the strict
//    recall of any map.
#include <cstddef>
#include <vector>

#include "perennial/core/polygon.hpp"
#include "perennial/core/pose2.hpp"
#include "perennial/map/tile_store.hpp"

namespace perennial::mapping {

struct MapTruthOptions {
  int occupied_above = 50;    ///< a cell is occupied when its value is above this (50: more hits than misses)
  double tolerance_m = 0.10;  ///< an occupied cell within this of a footprint belongs to it [m]
};

struct MapTruthResult {
  std::size_t structure_cells = 0;           ///< observed outline cells of the fixed structures
  std::size_t structure_occupied = 0;        ///< ... marked occupied
  std::size_t structure_occupied_near = 0;   ///< ... with an occupied cell in their 3x3 block
  std::size_t observable_cells = 0;          ///< outline cells seen from the true poses (reference given)
  std::size_t observable_occupied = 0;       ///< ... marked occupied
  std::size_t observable_occupied_near = 0;  ///< ... with an occupied cell in their 3x3 block
  std::size_t occupied_cells = 0;            ///< all occupied cells of the map
  std::size_t occupied_structure = 0;        ///< within tolerance of a structure footprint (fixed or not)
  std::size_t occupied_parked = 0;           ///< within tolerance of a parked vehicle (and not a structure)
  std::size_t occupied_other = 0;            ///< neither
  [[nodiscard]] double recall() const {
    return structure_cells ? double(structure_occupied) / double(structure_cells) : 0.0;
  }
  [[nodiscard]] double recall_near() const {
    return structure_cells ? double(structure_occupied_near) / double(structure_cells) : 0.0;
  }
  [[nodiscard]] double observable_recall() const {
    return observable_cells ? double(observable_occupied) / double(observable_cells) : 0.0;
  }
  [[nodiscard]] double observable_recall_near() const {
    return observable_cells ? double(observable_occupied_near) / double(observable_cells) : 0.0;
  }
  [[nodiscard]] double spurious_share() const {
    return occupied_cells ? double(occupied_other) / double(occupied_cells) : 0.0;
  }
};

/// `fixed` = footprints of the fixed structures (recall), `structures` = all structures, `parked` = the
/// day's parked vehicles (both for the spurious share). `reference`: the same day mapped at its true poses
/// (same grid), for the observable denominator; null: observable_* stay 0. Throws OptionsError when the
/// reference's grid differs from the map's.
MapTruthResult check_map_against_truth(const map::TileStore& store, const std::vector<Polygon>& fixed,
                                       const std::vector<Polygon>& structures,
                                       const std::vector<Polygon>& parked,
                                       const MapTruthOptions& options = {},
                                       const map::TileStore* reference = nullptr);

}  // namespace perennial::mapping

#pragma once
// A built map against known footprints (simulated worlds): how much of the fixed structures' outline the
// map marks occupied (recall), and how much of what it marks occupied is neither structure nor parked
// vehicle (spurious share: ghosts of moving objects, blur of a misplaced frame, noise).
//
// Structure cells = the cells the outline of each structure footprint passes through (the LiDAR sees
// surfaces, not the inside of a building). Only outline cells the map observed count (value != 50 in the
// 3x3 block around them): a wall the route never faces is not a miss.
#include <cstddef>
#include <vector>

#include "perennial/core/pose2.hpp"
#include "perennial/map/tile_store.hpp"

namespace perennial::mapping {

using Polygon = std::vector<Vec2>;  ///< convex or not, counter-clockwise ring, not closed

struct MapTruthOptions {
  int occupied_above = 50;    ///< a cell is occupied when its value is above this (50: more hits than misses)
  double tolerance_m = 0.10;  ///< an occupied cell within this of a footprint belongs to it [m]
};

struct MapTruthResult {
  std::size_t structure_cells = 0;          ///< observed outline cells of the fixed structures
  std::size_t structure_occupied = 0;       ///< ... marked occupied
  std::size_t structure_occupied_near = 0;  ///< ... with an occupied cell in their 3x3 block
  std::size_t occupied_cells = 0;           ///< all occupied cells of the map
  std::size_t occupied_structure = 0;       ///< within tolerance of a structure footprint (fixed or not)
  std::size_t occupied_parked = 0;          ///< within tolerance of a parked vehicle (and not a structure)
  std::size_t occupied_other = 0;           ///< neither
  [[nodiscard]] double recall() const { return structure_cells ? double(structure_occupied) / double(structure_cells) : 0.0; }
  [[nodiscard]] double recall_near() const {
    return structure_cells ? double(structure_occupied_near) / double(structure_cells) : 0.0;
  }
  [[nodiscard]] double spurious_share() const { return occupied_cells ? double(occupied_other) / double(occupied_cells) : 0.0; }
};

/// `fixed` = footprints of the fixed structures (recall), `structures` = all structures, `parked` = the
/// day's parked vehicles (both for the spurious share).
MapTruthResult check_map_against_truth(const map::TileStore& store, const std::vector<Polygon>& fixed,
                                       const std::vector<Polygon>& structures, const std::vector<Polygon>& parked,
                                       const MapTruthOptions& options = {});

}  // namespace perennial::mapping

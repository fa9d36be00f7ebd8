#pragma once
// A fixed-structure mask (learned or drawn) against the true footprints of a simulated world: recall on
// the fixed structures' outlines (what the LiDAR sees of them) and precision of the cells it marks fixed.
//
// Truth cells = the cells the outline of a fixed footprint passes through, counted only where the map was
// observed (a value other than unknown in the 3x3 block around the cell, as in mapping/map_truth): a wall
// the route never faces is not a miss. A mask cell is "on a fixed structure" when its centre lies within
// tolerance of a fixed footprint (inside it or near its edge); "on another static structure" when it lies
// near a structure that is not part of the fixed mask (a bush, a kerb); otherwise it is a false positive
// (a parked car, a ghost).
#include <cstddef>
#include <set>
#include <vector>

#include "perennial/core/polygon.hpp"
#include "perennial/map/fixed_mask.hpp"
#include "perennial/map/tile_store.hpp"

namespace perennial::map {

struct MaskEvaluationOptions {
  double tolerance_m =
      0.10;  ///< a mask cell this close to a footprint (from the cell's edge) belongs to it [m]
};

struct MaskEvaluation {
  std::size_t truth_cells = 0;       ///< observed outline cells of the fixed structures
  std::size_t truth_found = 0;       ///< ... marked fixed in the mask
  std::size_t truth_found_near = 0;  ///< ... with a fixed cell in their 3x3 block
  std::size_t mask_cells = 0;        ///< all fixed cells of the mask
  std::size_t mask_on_fixed = 0;     ///< within tolerance of a fixed footprint
  std::size_t mask_on_static = 0;    ///< within tolerance of another (not fixed) structure
  std::size_t mask_elsewhere = 0;    ///< neither
  [[nodiscard]] double recall() const {
    return truth_cells ? double(truth_found) / double(truth_cells) : 0.0;
  }
  [[nodiscard]] double recall_near() const {
    return truth_cells ? double(truth_found_near) / double(truth_cells) : 0.0;
  }
  [[nodiscard]] double precision() const {
    return mask_cells ? double(mask_on_fixed) / double(mask_cells) : 0.0;
  }
  /// Precision counting any static structure as right (the learner cannot know which of them a person
  /// would call "fixed").
  [[nodiscard]] double static_precision() const {
    return mask_cells ? double(mask_on_fixed + mask_on_static) / double(mask_cells) : 0.0;
  }
};

/// The cells the outlines of `polygons` pass through (each ring sampled at a quarter cell): the truth
/// cells of a mask (here) and of a built map (mapping/map_truth), the LiDAR sees surfaces, not insides.
std::set<CellIndex> outline_cells(const TileGrid& grid, const std::vector<Polygon>& polygons);

/// A set of footprints with their bounding boxes, for "is this point within tolerance of one of them".
/// Holds a reference to `polygons`: they must outlive it.
class FootprintSet {
 public:
  explicit FootprintSet(const std::vector<Polygon>& polygons);
  /// Whether p lies inside a footprint (even-odd rule, rings of >= 3 points) or within `tolerance` of an
  /// edge of one [m].
  [[nodiscard]] bool near(Vec2 p, double tolerance) const;

 private:
  struct Box {
    double x0, y0, x1, y1;
  };
  const std::vector<Polygon>& polygons_;
  std::vector<Box> boxes_;
};

/// Evaluates the mask tiles of `store`. `fixed`: footprints of the fixed structures; `other_static`:
/// footprints of the structures that are static but not in the fixed mask (may be empty).
MaskEvaluation evaluate_mask(const TileStore& store, const std::vector<Polygon>& fixed,
                             const std::vector<Polygon>& other_static,
                             const MaskEvaluationOptions& options = {});

/// The shapes of a fixed-structure GeoJSON as polygons: polygons as they are (outer ring), discs as
/// 16-gons, bands as one rectangle per segment.
std::vector<Polygon> mask_shape_polygons(const std::vector<MaskShape>& shapes);

}  // namespace perennial::map

#pragma once
// A polygon as the project's inputs and outputs give them (footprints of structures, world-file areas,
// GeoJSON rings): its vertices in order, the ring not closed (the last vertex is not the first again).
#include <vector>

#include "perennial/core/pose2.hpp"

namespace perennial {

using Polygon = std::vector<Vec2>;

}  // namespace perennial

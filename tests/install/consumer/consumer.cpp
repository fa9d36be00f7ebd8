// Scores an occupancy vector on a wall with eq. 1 through the installed headers and library: the index is
// higher at the true pose than 30 cm off. Prints the version and both indices; exits 1 if the order is wrong.
#include <cstdio>
#include <vector>

#include "perennial/core/version.hpp"
#include "perennial/map/sub_map.hpp"
#include "perennial/matching/matching_index.hpp"

int main() {
  namespace p = perennial;
  const p::map::TileGrid grid;
  p::map::SubMap sub(grid, {0, 0}, 200, 200);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) sub.set(x, y, x == 100 ? 100 : 0, false);  // a wall at x = 10.05 m
  std::vector<p::Point2f> points;
  for (int k = 0; k < 50; ++k) points.push_back({5.05f, static_cast<float>(k) * 0.2f - 5.0f});
  const double at = p::matching::matching_index_reference(sub, points, p::Pose2{5.0, 10.0, 0.0}, 0.0).index;
  const double off = p::matching::matching_index_reference(sub, points, p::Pose2{5.3, 10.0, 0.0}, 0.0).index;
  std::printf("perennial %s (commit %s): index %.3f at the pose, %.3f 30 cm off\n", p::version(),
              p::git_revision(), at, off);
  return at > off ? 0 : 1;
}

#pragma once
// Refinement of a lattice match below the cell size. Eq. 1 reads the cell under each point, so it is
// piecewise constant in the pose: the best sample is only as precise as the lattice. Here the occupancy
// is interpolated bilinearly between cell centres (a smooth version of the same map) and the pose is
// moved by Gauss-Newton to minimise sum w_i (1 - M(T p_i))^2, M = occupancy / 100, w_i = alpha on fixed
// cells (1 elsewhere, or everywhere when alpha = 0) -- the scan-to-map step of Hector mapping.
#include <Eigen/Core>
#include <span>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/map/sub_map.hpp"

namespace perennial::matching {

struct SubcellRefinerOptions {
  int max_iterations = 10;
  double max_shift_cells = 1.0;    ///< the refinement may not leave this radius around the start [cells]
  double max_yaw_shift_rad = 0.01;  ///< nor turn more than this [rad]
  double effective_points = 60.0;  ///< points of one scan are strongly correlated (map blur, cell size):
                                   ///< the information is that of this many independent points
};

struct SubcellRefinement {
  Pose2 pose;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< (x, y, yaw) from the Gauss-Newton Hessian
  bool converged = false;
  int iterations = 0;
  double cost = 0.0;  ///< mean weighted squared residual at the end
};

SubcellRefinement refine_subcell(const map::SubMap& map, std::span<const Point2f> points_car, const Pose2& start,
                                 double alpha, const SubcellRefinerOptions& options = {});

}  // namespace perennial::matching

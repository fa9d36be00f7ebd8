#pragma once
// Likelihood-field scan matching (beyond the paper): an alternative to eq. 1 for indoor 2D laser logs.
// Eq. 1 reads the occupancy of the one cell under each point, so a map whose walls are blurred (built from
// poses that jitter by a few centimetres, e.g. fr079's GMapping poses) has a peaked, multi-modal score.
// Here each point scores exp(-d^2 / (2 sigma^2)), d the distance to the nearest occupied cell: a smooth
// basin around every wall that a doubled wall only widens (the likelihood-field model of Thrun et al.,
// "Probabilistic Robotics" 6.4, used by AMCL and by IRIS LaMa's Loc2D). The field is computed once per
// sub-map (exact Euclidean distance transform, Felzenszwalb-Huttenlocher) and reused while the robot
// stays inside it; a match is the best of random poses around the prediction, refined by
// Levenberg-Marquardt on the bilinearly interpolated field, whose Hessian gives the covariance.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/map/sub_map.hpp"
#include "perennial/matching/match_result.hpp"

namespace perennial::matching {

struct LikelihoodFieldOptions {
  /// Cells at or above this occupancy (0..100, 50 unknown) are obstacles. 60: a wall seen in a few scans
  /// more often than passed through (cells never observed stay 50 and are not obstacles).
  int occupied_threshold = 60;
  /// Width of each wall's basin [m]: the laser noise plus the map's blur (fr079: ~3 cm of pose jitter).
  double sigma_m = 0.10;
  /// Distances are capped here [m]: the field is exp(-12.5) ~ 0 beyond 5 sigma anyway.
  double max_distance_m = 0.5;
  void validate() const;
};

/// The field over one sub-map's rectangle, value at cell centres, bilinear in between.
class LikelihoodField {
 public:
  LikelihoodField() = default;
  LikelihoodField(const map::SubMap& map, const LikelihoodFieldOptions& options = {});

  struct Sample {
    double value = 0.0;  ///< field value in [0, 1] (0 outside the rectangle)
    double d_dx = 0.0;   ///< gradient in the map frame [1/m]
    double d_dy = 0.0;
    bool inside = false;
  };
  /// The field at map-frame position (x, y) [m] (inline: the matcher's inner loop).
  [[nodiscard]] Sample sample(double x, double y) const {
    Sample s;
    // Cell centres at integer + 0.5 in cell units from the south-west corner.
    const double u = (x - origin_m_.x) * inverse_resolution_ - 0.5;
    const double v = (y - origin_m_.y) * inverse_resolution_ - 0.5;
    const double fu = std::floor(u), fv = std::floor(v);
    if (!(fu >= 0.0 && fv >= 0.0 && fu + 1.0 < width_ && fv + 1.0 < height_)) return s;
    const int i = static_cast<int>(fu), j = static_cast<int>(fv);
    const double a = u - fu, b = v - fv;
    const float* row =
        &field_[static_cast<std::size_t>(j) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(i)];
    const double m00 = row[0], m10 = row[1], m01 = row[width_], m11 = row[width_ + 1];
    s.value = (1 - b) * ((1 - a) * m00 + a * m10) + b * ((1 - a) * m01 + a * m11);
    s.d_dx = ((1 - b) * (m10 - m00) + b * (m11 - m01)) * inverse_resolution_;
    s.d_dy = ((1 - a) * (m01 - m00) + a * (m11 - m10)) * inverse_resolution_;
    s.inside = true;
    return s;
  }
  /// The field at the centre of sub-map cell (ix, iy) (no bounds check).
  [[nodiscard]] float at(int ix, int iy) const { return field_[static_cast<std::size_t>(iy) * width_ + ix]; }
  /// Distance to the nearest obstacle at the centre of cell (ix, iy), capped at max_distance_m [m].
  [[nodiscard]] double distance_at(int ix, int iy) const;
  /// True when the disc of `radius` around `center` lies inside the rectangle.
  [[nodiscard]] bool covers(Vec2 center, double radius) const;
  [[nodiscard]] bool empty() const { return field_.empty(); }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] std::size_t obstacles() const { return obstacles_; }

 private:
  Vec2 origin_m_{};  // south-west corner [m]
  double resolution_ = 0.05;
  double inverse_resolution_ = 20.0;
  int width_ = 0, height_ = 0;
  double max_distance_m_ = 0.5;
  std::vector<float> field_;
  std::vector<float> distance_;
  std::size_t obstacles_ = 0;
};

struct LikelihoodMatcherOptions {
  int num_poses = 100;              ///< random poses scored around the prediction before refining
  double spread_scale = 3.0;        ///< search sigma = spread_scale * the predicted pose's sigma
  double min_sigma_xy_m = 0.05;     ///< floor of the search sigma in x and y [m]
  double max_sigma_xy_m = 1.0;      ///< ceiling [m]
  double min_sigma_yaw_rad = 0.01;  ///< floor of the search sigma in yaw [rad]
  double max_sigma_yaw_rad = 0.15;  ///< ceiling [rad]
  std::size_t sample_points = 120;  ///< points (evenly thinned) scoring the random poses; all refine
  /// Coarse to fine: the random poses scored first on this many points, the best coarse_keep of them
  /// again on sample_points (0: every pose on sample_points).
  std::size_t coarse_points = 0;
  std::size_t coarse_keep = 10;
  /// The best sample replaces the prediction as the refinement's start only when its mean field value is
  /// higher by this much (a corridor scores the same all along its axis).
  double sample_margin = 0.05;
  int max_iterations = 25;  ///< Levenberg-Marquardt iterations
  /// Converged when a kept step moves less than this [m] and turns less than this [rad] ...
  double converged_step_m = 1e-4;
  double converged_step_rad = 1e-5;
  /// ... or when the damping has grown past this with no step lowering the cost (at the minimum).
  double max_lambda = 1e4;
  double max_shift_m = 0.6;         ///< the refinement may not move farther than this from the best sample
  double max_yaw_shift_rad = 0.15;  ///< nor turn more than this [rad]
  /// A match whose mean field value (1: every point on a wall) is under this feeds nothing to the filter.
  double acceptance_score = 0.25;
  double effective_points = 60.0;           ///< points of one scan are correlated: information of this many
  double min_sigma_xy_result_m = 0.01;      ///< floor of the reported position sigma [m]
  double min_sigma_yaw_result_rad = 0.002;  ///< floor of the reported yaw sigma [rad]
  /// Local first (LikelihoodFieldMatcher): refine from the start it is given, and score the random poses
  /// only when that fit is poor, under poor_fit_ratio times the recent typical score; the random poses
  /// then spread at least fallback_min_sigma_* (a fit that failed says the prediction's own sigma is not
  /// to be trusted). false: the random poses at every match (match_likelihood_field).
  bool local_first = false;
  double poor_fit_ratio = 0.85;
  double fallback_min_sigma_xy_m = 0.15;
  double fallback_min_sigma_yaw_rad = 0.10;
  LikelihoodFieldOptions field;
  void validate() const;
};

/// Mean field value of the points (robot frame) placed at `pose`.
double likelihood_score(const LikelihoodField& field, std::span<const Point2f> points, const Pose2& pose);

/// Mean field value of the points at `pose`, the points sampled evenly, at most `max_points` of them.
double likelihood_score_thinned(const LikelihoodField& field, std::span<const Point2f> points,
                                const Pose2& pose, std::size_t max_points);

/// Levenberg-Marquardt on all points from `start` (no random poses) and the covariance of the fit:
/// match_likelihood_field's step 2 and 3 (`no_fit_covariance` when the points constrain nothing).
MatchResult refine_likelihood_field(const LikelihoodField& field, std::span<const Point2f> points,
                                    const Pose2& start, const Eigen::Matrix3d& no_fit_covariance,
                                    const LikelihoodMatcherOptions& options);

/// Matches the points (robot frame) around `predicted` whose covariance sets the search spread. score: the
/// mean field value over the points at the pose; accepted: score >= acceptance_score; refined: the
/// Levenberg-Marquardt refinement converged; iterations: its iterations; evaluations: poses sampled.
MatchResult match_likelihood_field(const LikelihoodField& field, std::span<const Point2f> points,
                                   const Pose2& predicted, const Eigen::Matrix3d& predicted_covariance,
                                   const LikelihoodMatcherOptions& options, std::mt19937_64& rng);

}  // namespace perennial::matching

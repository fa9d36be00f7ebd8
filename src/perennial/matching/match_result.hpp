#pragma once
// The result of every matcher of the project, as small_gicp returns one registration result for all its
// methods: the eq. 1 random-pose matcher (scan_matcher.hpp), the likelihood-field matcher
// (likelihood_field.hpp) and the point-to-line ICP of map building (scan_to_scan.hpp). The pose and its
// covariance feed a filter or a chain; the score says how well the scan fits there, in the matcher's own
// terms (score_name(MatcherKind) in map_matcher.hpp); accepted is the matcher's own threshold on it.
#include <Eigen/Core>
#include <cstddef>

#include "perennial/core/pose2.hpp"
#include "perennial/matching/matching_index.hpp"

namespace perennial::matching {

struct MatchResult {
  Pose2 pose;  ///< T_map_car (scan-to-scan: T_prev_cur, the current car frame in the previous one)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< of (x, y, yaw)
  /// Eq. 1 matching index at the best lattice pose (eq. 1 matcher, scan-to-scan), in [0, 1], 0.5 "no
  /// information"; or the mean likelihood-field value at the pose (likelihood matcher), in [0, 1].
  double score = 0.0;
  bool accepted = false;  ///< score at or over the matcher's acceptance threshold
  /// The final refinement converged: sub-cell Gauss-Newton (eq. 1), Levenberg-Marquardt (likelihood),
  /// point-to-line (scan-to-scan; false there: the pose is the lattice pose, up to half a cell off).
  bool refined = false;
  int evaluations = 0;     ///< poses scored
  int iterations = 0;      ///< hill-climbing steps (eq. 1) or Levenberg-Marquardt iterations (likelihood)
  std::size_t points = 0;  ///< scan points matched
  /// Eq. 1 only: the best sample far from the answer (ambiguity) and the counts at the best lattice pose.
  double second_best_score = 0.0;
  MatchingIndexResult detail;
};

}  // namespace perennial::matching

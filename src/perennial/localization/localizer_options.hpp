#pragma once
// Options of one localization drive (paper section V), one struct per component, defaults from the paper
// where it gives them (update every 5 m with delta 6) and documented choices elsewhere.
#include <cstdint>
#include <optional>
#include <vector>

#include "perennial/core/car_body.hpp"
#include "perennial/filter/odometry.hpp"
#include "perennial/filter/pose_filter.hpp"
#include "perennial/localization/integrity.hpp"
#include "perennial/map/map_frame.hpp"
#include "perennial/map/tile_cache.hpp"
#include "perennial/matching/likelihood_field.hpp"
#include "perennial/matching/map_matcher.hpp"
#include "perennial/matching/scan_matcher.hpp"
#include "perennial/matching/wide_search.hpp"
#include "perennial/sensor/occupancy_vector_builder.hpp"

namespace perennial::localization {

/// The paper's three cases: 1 no update, 2 update without mask, 3 update except the fixed mask.
enum class UpdateMode : std::uint8_t { kNone, kAll, kMasked };

const char* to_string(UpdateMode mode);
/// Parses "none", "all" or "masked"; throws OptionsError otherwise.
UpdateMode parse_update_mode(const std::string& text);

/// How a lost localizer finds itself again: wide searches around the GPS fix when there is one (else
/// around the dead-reckoned estimate), growing attempt after attempt, until one answer passes and is unique.
struct RecoveryOptions {
  std::vector<double> radii_m = {3.0, 6.0, 12.0};  ///< search radius of attempt 1, 2, ... (then the last)
  /// At most one wide search per this much drive time: a 12 m search over every heading costs about a
  /// second of one core, and the car has to move to new structures before a new search can succeed.
  double attempt_every_s = 2.0;
  /// Headings searched: +- this around the estimate's (pi: any; a kidnapped car may face anywhere).
  double yaw_half_range_rad = 3.14159265358979;
  /// The answer must beat the best distinct other pose by this much of eq. 1: a lot has rows alike, and
  /// picking one of two equal answers is how a localizer gets lost for good.
  double min_margin = 0.02;
  matching::WideSearchOptions search;  ///< radius and heading range set per attempt
};

struct LocalizerOptions {
  UpdateMode update = UpdateMode::kMasked;
  double alpha_masked = 1.5;    ///< eq. 1 alpha in masked mode (the paper: alpha > 1; 0 otherwise).
                                ///< Measured on simulated day 1: 1.5 keeps 4 cm lateral std, 4 gives 47 cm
  double match_every_m = 1.0;   ///< match after this distance travelled ...
  double match_every_s = 0.5;   ///< ... or this time elapsed, whichever first (paper section V)
  double update_every_m = 5.0;  ///< map update period (paper: 5 m)
  map::MapUpdateOptions map_update;            ///< delta = 6 (paper)
  double max_point_range_m = 40.0;             ///< points farther than this are not matched (sparse, blurred)
  double car_body_margin_m = kCarBodyMarginM;  ///< returns within this of the car's body are dropped [m]
  /// The sub-map must hold the disc of radius max_point_range_m + this around the prediction. The
  /// likelihood field needs at least its max_distance_m here (an obstacle beyond the sub-map is unseen).
  double submap_margin_m = 3.0;
  /// The sub-map is assembled this much wider and reused by the following matches while the disc they
  /// need (radius max_point_range_m + submap_margin_m around the prediction) stays inside it and the map
  /// has not changed (a map update, a recovery): every cell a fresh sub-map would hold reads the same
  /// (only a point beyond a fresh one's edge, more than submap_margin_m past the scan range, would read
  /// its cell instead of unknown). 0: no wider (kept only while the car stands). Must be >= 0.
  double submap_reuse_m = 6.0;
  /// With no map update: the matcher's field (the likelihood matcher's distance transform) is made once,
  /// over every tile of the map, when the localizer starts, and kept; no sub-map per match. false: per
  /// sub-map (submap_reuse_m). Ignored with a map update (the map changes under the field).
  bool static_map_field = false;
  /// Odometry faults (a frozen odometry, then the missed motion released in one step): the match starts
  /// from the odometry's prediction or from the last match's pose moved as the previous matches moved
  /// (constant velocity), whichever the scan fits better by fault_margin (MapMatcher::quick_fit); when the
  /// latter, the odometry since the last match is dropped for that motion (a matcher without quick_fit,
  /// eq. 1, skips that comparison). And frozen odometry is followed (freeze_min_step_m below).
  bool odometry_fault_check = false;
  double fault_margin = 0.05;
  /// The two starts closer than this (position [m] and heading [rad]) are not compared: they lie in one
  /// basin of the field and the refinement from either ends alike.
  double fault_min_gap_m = 0.05;
  double fault_min_gap_rad = 0.03;
  /// Motion the constant-velocity start took beyond the odometry is paid back by the odometry's next
  /// steps (a release counts only once) for this long [s], then forgotten.
  double fault_credit_s = 3.0;
  /// Frozen odometry (odometry_fault_check): no motion at all since the last match (ds and dyaw exactly 0)
  /// right after a step of more than freeze_min_step_m or freeze_min_turn_rad a scan. A moving robot's
  /// encoders are never exactly still, and it slows down before it stops: the freeze is followed at the
  /// odometry's motion per scan before it, the filter's position and heading widened by
  /// freeze_step_sigma_* a scan (how far that guess may be off); the release is the pose before the freeze
  /// moved by the odometry's whole motion since (counted once, whatever the matches in the freeze did).
  double freeze_min_step_m = 0.02;
  double freeze_min_turn_rad = 0.02;
  double freeze_step_sigma_m = 0.03;
  double freeze_step_sigma_rad = 0.05;
  /// A freeze longer than this [s] is taken as a stop: the pose before it, moved by the odometry, again.
  double freeze_max_s = 3.0;
  /// The motion per scan followed is the odometry's mean over the last this many scans before the freeze
  /// (none of them frozen or a release), per scan rather than per second: a sensor scans at its own rate,
  /// while logged stamps bunch up (intel has scans 1 ms apart).
  std::size_t velocity_window_scans = 3;
  /// Eq. 1 matcher only: the occupancy vector thinned to at most this many points (0: all). The
  /// likelihood matcher thins its samples itself (LikelihoodMatcherOptions::sample_points).
  std::size_t max_points = 6000;
  double divergence_m = 1.0;  ///< "diverged" when the position error ever exceeds this [m]
  /// No wheel speeds for longer than this [s] (a bridged odometry step, filter::OdometryStep::bridged):
  /// the prediction is a guess, and the vehicle is declared lost (the recovery's wide searches find it
  /// again). Measured on a simulated day with 14 s of wheel speeds cut: the estimate left by 0.8 m within
  /// 0.7 s and by 45 m before the speeds came back.
  double max_odometry_gap_s = 1.0;
  /// The map is updated only from a pose the localizer trusts (beyond the paper): after the vehicle was
  /// lost, not before this many consecutive matches are accepted, unsuspicious and judged "tracking" ...
  std::size_t update_resume_after_matches = 10;
  /// ... and never while the filter's position sigma (the larger axis) exceeds this [m].
  double update_max_position_sigma_m = 0.2;
  /// Of the initial pose (at least; the RTK filter's own covariance there when larger). Measured: 1 m /
  /// 3 deg lets the wide first searches lock onto the lot's periodic rows (2.6 m errors on two days of
  /// three); 0.3 m / 2 deg does not, but cannot absorb an RTK start more than ~1 m off (day 4 of seed 1).
  Eigen::Matrix3d initial_covariance = Eigen::Vector3d(0.30 * 0.30, 0.30 * 0.30, 0.035 * 0.035).asDiagonal();
  /// With integrity disabled: after this many consecutive matches refused by the filter's gate the gate
  /// yields once (a filter that refuses every match can never recover from its own error). With integrity
  /// on, refusals make the vehicle lost and the recovery's wide search decides instead.
  std::size_t gate_yield_after = 5;
  /// ... and only for a match whose score (MatchResult::score) is at least this (0: any match).
  double yield_min_score = 0.0;
  IntegrityOptions integrity;  ///< lost or not (integrity.hpp)
  RecoveryOptions recovery;
  std::uint64_t seed = 1;  ///< the matcher's random poses
  /// The map matcher (matching/map_matcher.hpp): eq. 1 (the paper's) or the likelihood field.
  matching::MatcherKind matcher_kind = matching::MatcherKind::kMatchingIndex;
  /// Eq. 1 matcher (matcher_kind kMatchingIndex; the recovery's wide search refines with it either way).
  matching::ScanMatcherOptions matcher;
  /// Likelihood-field matcher (matcher_kind kLikelihoodField): field sigma 0.10 m (the tiles' cell) and an
  /// acceptance score of 0.05, not the indoor 0.25: on a changed lot most points fall on cars the map does
  /// not have, and the right pose's mean field value drops as eq. 1's index does (docs/matchers.md).
  matching::LikelihoodMatcherOptions likelihood = [] {
    matching::LikelihoodMatcherOptions m;
    m.acceptance_score = 0.05;
    return m;
  }();
  filter::PoseFilterOptions filter = [] {
    filter::PoseFilterOptions f;
    f.gate_probability = 0.999;  // a match far outside the filter's belief is an outlier, not a correction
    return f;
  }();
  filter::OdometryOptions odometry;
  sensor::OccupancyVectorOptions occupancy;
  map::TileCacheOptions cache;
  void validate() const;
};

}  // namespace perennial::localization

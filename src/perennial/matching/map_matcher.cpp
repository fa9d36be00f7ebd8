#include "perennial/matching/map_matcher.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "perennial/core/error.hpp"

namespace perennial::matching {

const char* to_string(MatcherKind kind) {
  switch (kind) {
    case MatcherKind::kMatchingIndex:
      return "index";
    case MatcherKind::kLikelihoodField:
      return "likelihood";
  }
  return "?";
}

MatcherKind parse_matcher_kind(const std::string& text) {
  if (text == "index") return MatcherKind::kMatchingIndex;
  if (text == "likelihood") return MatcherKind::kLikelihoodField;
  throw OptionsError(fmt::format("matcher '{}' is not one of index, likelihood", text));
}

const char* score_name(MatcherKind kind) {
  return kind == MatcherKind::kLikelihoodField ? "likelihood_score" : "matching_index";
}

MatchingIndexMatcher::MatchingIndexMatcher(const ScanMatcherOptions& options)
    : matcher_(options), first_matcher_([&] {
        ScanMatcherOptions first = options;
        first.climb_switch_margin = 0.0;
        return first;
      }()) {}

MatchResult MatchingIndexMatcher::match(const OccupancyVector& scan, const Pose2& predicted,
                                        const Eigen::Matrix3d& predicted_covariance, std::mt19937_64& rng) {
  if (sub_map_ == nullptr) throw std::logic_error("MatchingIndexMatcher::match before use_sub_map");
  return (matches_++ == 0 ? first_matcher_ : matcher_)
      .match(*sub_map_, scan, predicted, predicted_covariance, rng);
}

LikelihoodFieldMatcher::LikelihoodFieldMatcher(const LikelihoodMatcherOptions& options) : options_(options) {
  options_.validate();
}

void LikelihoodFieldMatcher::use_sub_map(const map::SubMap& sub_map) {
  field_ = LikelihoodField(sub_map, options_.field);
  has_field_ = true;
}

MatchResult LikelihoodFieldMatcher::match(const OccupancyVector& scan, const Pose2& predicted,
                                          const Eigen::Matrix3d& predicted_covariance, std::mt19937_64& rng) {
  if (!has_field_) throw std::logic_error("LikelihoodFieldMatcher::match before use_sub_map");
  if (!options_.local_first) {
    ++searches_;
    return match_likelihood_field(field_, scan.points, predicted, predicted_covariance, options_, rng);
  }
  // The refinement from the prediction alone is right at most scans (the odometry moved the robot less
  // than the field's basin); the random poses are for the others, which fit worse than the recent ones.
  MatchResult m = refine_likelihood_field(field_, scan.points, predicted, predicted_covariance, options_);
  m.evaluations = 1;
  const bool poor = typical_score_ <= 0.0 || m.score < options_.poor_fit_ratio * typical_score_;
  if (poor && options_.num_poses > 0) {
    ++searches_;
    LikelihoodMatcherOptions wide = options_;
    wide.min_sigma_xy_m = std::max(wide.min_sigma_xy_m, wide.fallback_min_sigma_xy_m);
    wide.max_sigma_xy_m = std::max(wide.max_sigma_xy_m, wide.min_sigma_xy_m);
    wide.min_sigma_yaw_rad = std::max(wide.min_sigma_yaw_rad, wide.fallback_min_sigma_yaw_rad);
    wide.max_sigma_yaw_rad = std::max(wide.max_sigma_yaw_rad, wide.min_sigma_yaw_rad);
    MatchResult s = match_likelihood_field(field_, scan.points, predicted, predicted_covariance, wide, rng);
    s.evaluations += m.evaluations;
    if (s.score > m.score) m = s;
  }
  // The typical score follows the accepted fits (a place whose walls the map has fewer of lowers it).
  if (m.accepted) typical_score_ = typical_score_ <= 0.0 ? m.score : 0.9 * typical_score_ + 0.1 * m.score;
  return m;
}

std::optional<double> LikelihoodFieldMatcher::quick_fit(const OccupancyVector& scan,
                                                        const Pose2& pose) const {
  if (!has_field_) return std::nullopt;
  return likelihood_score_thinned(field_, scan.points, pose, options_.sample_points);
}

std::unique_ptr<MapMatcher> make_map_matcher(MatcherKind kind, const ScanMatcherOptions& index,
                                             const LikelihoodMatcherOptions& likelihood) {
  if (kind == MatcherKind::kLikelihoodField) return std::make_unique<LikelihoodFieldMatcher>(likelihood);
  return std::make_unique<MatchingIndexMatcher>(index);
}

}  // namespace perennial::matching

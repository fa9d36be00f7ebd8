#include "perennial/matching/map_matcher.hpp"

#include <fmt/format.h>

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
  return match_likelihood_field(field_, scan.points, predicted, predicted_covariance, options_, rng);
}

std::unique_ptr<MapMatcher> make_map_matcher(MatcherKind kind, const ScanMatcherOptions& index,
                                             const LikelihoodMatcherOptions& likelihood) {
  if (kind == MatcherKind::kLikelihoodField) return std::make_unique<LikelihoodFieldMatcher>(likelihood);
  return std::make_unique<MatchingIndexMatcher>(index);
}

}  // namespace perennial::matching

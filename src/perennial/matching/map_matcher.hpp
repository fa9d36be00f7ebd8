#pragma once
// The localizer's map matcher behind one interface (MatcherKind): the paper's eq. 1 random-pose matcher
// (scan_matcher.hpp) or the likelihood field (likelihood_field.hpp). Both place an occupancy vector on
// the sub-map around a prediction and return a MatchResult; the filter, the gate, the integrity monitor
// and the map update around them are the same (localization/localizer.hpp).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/map/sub_map.hpp"
#include "perennial/matching/likelihood_field.hpp"
#include "perennial/matching/match_result.hpp"
#include "perennial/matching/scan_matcher.hpp"

namespace perennial::matching {

enum class MatcherKind : std::uint8_t {
  kMatchingIndex,    ///< eq. 1 (the paper)
  kLikelihoodField,  ///< beyond the paper: smooth basins around walls, for blurred indoor maps
};

/// "index" or "likelihood" (the CLI's --matcher values).
const char* to_string(MatcherKind kind);
/// Parses "index" or "likelihood"; throws OptionsError otherwise.
MatcherKind parse_matcher_kind(const std::string& text);
/// What MatchResult::score is for this matcher: "matching_index" or "likelihood_score" (errors.csv).
const char* score_name(MatcherKind kind);

class MapMatcher {
 public:
  virtual ~MapMatcher() = default;
  /// The sub-map the next matches are on (the caller keeps it alive and unchanged until the next call:
  /// a new one after the map changed under it). The likelihood matcher computes its field here, once.
  virtual void use_sub_map(const map::SubMap& sub_map) = 0;
  /// Matches `scan` (car frame) around `predicted` (T_map_car), whose covariance sets the search spread.
  virtual MatchResult match(const OccupancyVector& scan, const Pose2& predicted,
                            const Eigen::Matrix3d& predicted_covariance, std::mt19937_64& rng) = 0;
  /// How well `scan` fits at `pose`, quickly (a thinned scan, no search), higher is better; nullopt when
  /// the matcher has no such measure (eq. 1). The localizer compares rival predictions with it.
  [[nodiscard]] virtual std::optional<double> quick_fit(const OccupancyVector& scan,
                                                        const Pose2& pose) const {
    (void)scan;
    (void)pose;
    return std::nullopt;
  }
  /// Searches (random poses scored) run so far: eq. 1 at every match, the likelihood matcher at every match
  /// or, local first, after a poor fit only.
  [[nodiscard]] virtual std::size_t searches() const = 0;
};

/// Eq. 1: ScanMatcher. The first match of a drive has no estimate to stay near yet, so there the highest
/// climbed peak wins (ScanMatcherOptions::climb_switch_margin = 0).
class MatchingIndexMatcher final : public MapMatcher {
 public:
  explicit MatchingIndexMatcher(const ScanMatcherOptions& options);
  void use_sub_map(const map::SubMap& sub_map) override { sub_map_ = &sub_map; }
  MatchResult match(const OccupancyVector& scan, const Pose2& predicted,
                    const Eigen::Matrix3d& predicted_covariance, std::mt19937_64& rng) override;
  [[nodiscard]] std::size_t searches() const override { return matches_; }

 private:
  ScanMatcher matcher_;
  ScanMatcher first_matcher_;
  const map::SubMap* sub_map_ = nullptr;
  std::size_t matches_ = 0;
};

/// The likelihood field of the current sub-map (built in use_sub_map), matched by match_likelihood_field.
class LikelihoodFieldMatcher final : public MapMatcher {
 public:
  explicit LikelihoodFieldMatcher(const LikelihoodMatcherOptions& options);
  void use_sub_map(const map::SubMap& sub_map) override;
  MatchResult match(const OccupancyVector& scan, const Pose2& predicted,
                    const Eigen::Matrix3d& predicted_covariance, std::mt19937_64& rng) override;
  [[nodiscard]] std::optional<double> quick_fit(const OccupancyVector& scan,
                                                const Pose2& pose) const override;
  [[nodiscard]] std::size_t searches() const override { return searches_; }

 private:
  LikelihoodMatcherOptions options_;
  LikelihoodField field_;
  bool has_field_ = false;
  double typical_score_ = 0.0;  ///< running mean of recent good fits (local_first)
  std::size_t searches_ = 0;
};

std::unique_ptr<MapMatcher> make_map_matcher(MatcherKind kind, const ScanMatcherOptions& index,
                                             const LikelihoodMatcherOptions& likelihood);

}  // namespace perennial::matching

#pragma once
// The relation metric of the Freiburg SLAM benchmark (Kuemmerle et al., "On measuring the accuracy of SLAM
// algorithms", Autonomous Robots 2009): for each reference relation (t1, t2, delta*) the estimated motion
// delta = inv(P(t1)) * P(t2) is compared with delta*; the error is inv(delta*) * delta, reported as its
// translation norm [m] and its absolute rotation angle [deg], averaged over the relations.
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <span>
#include <string_view>
#include <vector>

#include "perennial/core/pose2.hpp"
#include "perennial/evaluation/statistics.hpp"
#include "perennial/filter/trajectory.hpp"

namespace perennial::evaluation {

/// A reference relation: the true motion of the robot from t1 to t2, in the frame of the pose at t1.
struct Relation {
  double t1 = 0.0;
  double t2 = 0.0;
  Pose2 motion{};
};

/// Reads `t1 t2 x y z roll pitch yaw` lines (the benchmark's .relations files; z, roll and pitch are
/// ignored: the benchmark is planar). Strict: errors name the source and line.
[[nodiscard]] std::vector<Relation> read_relations(std::istream& in,
                                                   std::string_view source = "<relations stream>");
[[nodiscard]] std::vector<Relation> read_relations_file(const std::filesystem::path& path);

struct RelationOptions {
  /// A pose whose stamp is within this of the relation's time is used as is [s] (the benchmark's stamps
  /// are the scans' own, so an estimate that has the scan has it exactly).
  double match_tolerance_s = 1e-3;
  /// Otherwise interpolate between the neighbouring poses...
  bool interpolate = true;
  /// ...if they are at most this far apart [s]: across a longer span interpolation invents the motion
  /// (the Intel GMapping poses, ~3 s apart, score 0.13 m interpolated versus 0.036 m on exact stamps).
  double max_interpolation_gap_s = 0.5;
};

struct RelationError {
  double t1 = 0.0;
  double t2 = 0.0;
  double translation_m = 0.0;  ///< |trans(inv(delta*) * delta)|
  double rotation_deg = 0.0;   ///< |rot(inv(delta*) * delta)|
};

struct RelationEvaluation {
  std::size_t used = 0;                ///< relations with both poses available
  std::size_t unusable = 0;            ///< a pose neither matched nor interpolable
  std::size_t interpolated_poses = 0;  ///< relation ends that were interpolated (not exact)
  Summary translation_m;               ///< over the used relations (population std)
  Summary rotation_deg;
  std::vector<RelationError> errors;  ///< per used relation, in input order
};

[[nodiscard]] RelationEvaluation evaluate_relations(const filter::Trajectory& estimate,
                                                    std::span<const Relation> relations,
                                                    const RelationOptions& options = {});

}  // namespace perennial::evaluation

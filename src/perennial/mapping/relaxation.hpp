#pragma once
// Geo-positioning of a buffer of map frames by relaxation (paper section IV, after ITSC 2015 "multiple
// maps"): two rigid paths, the chain of matched frames P_f_j and the GPS (odometry+RTK filter) path P_g_j
// with its position variances sigma^2_g_j. Every frame is pulled from its matched position toward its GPS
// point by a spring force F_j = (P_g_j - P_f_j) / sigma^2_g_j; neither path deforms, so the chain moves as
// one rigid body (a translation and a rotation) until the forces balance. The rest position minimises the
// spring energy
//     E(R, t) = 1/2 sum_j |P_g_j - (R P_f_j + t)|^2 / sigma^2_g_j  (+ 1/2 dyaw^2 / sigma^2_yaw, optional)
// which, without the yaw term, is the weighted 2D Procrustes (Umeyama) problem with a closed form
// (weighted_rigid_alignment below, the test reference of the relaxation).
//
// The optional yaw term is the chain's own heading confidence: it keeps the rotation defined when the
// frames of the buffer are (nearly) at one point, e.g. the car standing still, where the springs exert no
// torque lever.
#include <limits>
#include <span>
#include <vector>

#include "perennial/core/pose2.hpp"

namespace perennial::mapping {

struct RelaxationOptions {
  int max_iterations = 100;
  double tolerance_m = 1e-7;        ///< stop when a step moves no frame by more than this [m]
  /// Sigma of the chain's heading about its initial placement [rad]; infinity = no yaw term (pure eq.).
  double chain_yaw_sigma_rad = 0.01;
  void validate() const;  ///< throws OptionsError
};

struct RelaxationResult {
  Pose2 correction;            ///< T_geo_chain: applied to every frame pose, P_j <- correction * P_j
  std::vector<Pose2> poses;    ///< the optimised frame poses
  int iterations = 0;
  bool converged = false;
  double initial_energy = 0.0;  ///< E before (spring part only) [-, chi^2 units]
  double final_energy = 0.0;    ///< E after (spring part only)
  double rms_residual_m = 0.0;  ///< weighted RMS distance frame -> GPS point after relaxation [m]
};

/// Relaxes the chain `frames` toward `gps` (same size, >= 1) with weights 1 / variance (variances > 0).
/// Throws OptionsError on mismatched sizes, non-positive or non-finite variances.
RelaxationResult relax_chain(std::span<const Pose2> frames, std::span<const Vec2> gps,
                             std::span<const double> variances, const RelaxationOptions& options = {});

/// Closed-form weighted rigid alignment (Umeyama without scale, 2D): the T minimising
/// sum w_j |b_j - T a_j|^2. With one point (or all points coincident) the rotation is identity.
Pose2 weighted_rigid_alignment(std::span<const Vec2> a, std::span<const Vec2> b, std::span<const double> weights);

/// The spring energy 1/2 sum w_j |b_j - T a_j|^2.
double alignment_energy(const Pose2& T, std::span<const Vec2> a, std::span<const Vec2> b,
                        std::span<const double> weights);

}  // namespace perennial::mapping

#pragma once
// Geo-positioning of the chain of map frames as an elastic chain (a generalisation of the relaxation of
// relaxation.hpp, paper section IV). The paper holds the chain of a buffer rigid and pulls it onto the
// GPS path. The chain inside a buffer is precise, but rigid buffers follow the RTK filter's correlated
// errors and meet with seams, and turn with the GPS noise where the fix is only float (docs/tuning.md).
//
// Here each link of the chain is a spring of its own stiffness (the match's precision), each RTK fix a
// spring on the antenna point (lever arm) of the chain interpolated to the fix's stamp, with the fix's
// own variance (fixes are independent, the filter's samples are not), and every frame a weak spring on the
// filter's heading (it only fixes the heading where the fixes cannot: standing still). The rest position
// minimises
//     E = 1/2 sum_links |z_j - (P_{j-1}^-1 P_j)|^2_{S_j} + 1/2 sum_fixes |g_k - A(P(t_k))|^2 / s^2_k
//         + 1/2 sum_frames (yaw_j - yaw_g_j)^2 / s^2_yaw   (+ 1/2 k^2 / s^2_k with estimate_scale, the
//         link translations then read (1 + k) z_j)
// solved by Gauss-Newton on the sparse (block-tridiagonal) normal equations. With infinitely stiff links
// it is the rigid relaxation. Frames already projected onto the tiles are held fixed (the first frame of a
// window), so the windows of a fixed-lag run join without seams.
#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "perennial/core/pose2.hpp"

namespace perennial::mapping {

struct ChainSmootherOptions {
  int max_iterations = 8;
  double tolerance_m = 1e-6;              ///< stop when a step moves no frame by more than this [m]
  double heading_prior_sigma_rad = 0.05;  ///< weak spring of every frame's yaw to the filter's heading
  /// One more unknown per window: a scale (1 + k) on every link's translation. A chain that is short or
  /// long by a constant factor (wheel scale in an odometry prior, a range bias: on simulated day 1 the
  /// matched chain was 0.19 % short) otherwise meets the fixes of a 300-frame window 0.26 m off, and the
  /// springs spread that over the links as a sawtooth.
  bool estimate_scale = false;
  double scale_prior_sigma = 0.01;  ///< spring of k to 0 (the scale is 1 unless the fixes say otherwise)
  void validate() const;            ///< throws OptionsError
};

/// A link of the chain: the relative pose T_prev_cur of a frame in the previous one and its sigmas.
struct ChainLink {
  Pose2 T_prev_cur;
  Eigen::Vector3d sigma{0.01, 0.01, 0.001};  ///< along x, y of the previous frame [m] and yaw [rad]
};

/// A GPS fix: the antenna position in the map frame at a stamp, with its horizontal variance.
struct ChainFix {
  double stamp = 0.0;
  Vec2 antenna{};
  double variance = 1e-4;  ///< [m^2]
};

struct ChainSmootherResult {
  std::vector<Pose2> poses;
  int iterations = 0;
  std::size_t fixes_used = 0;
  double rms_fix_residual_m = 0.0;  ///< RMS distance antenna -> fix after the solve [m]
  double scale = 1.0;               ///< the links' scale found (1 unless estimate_scale)
};

/// Solves the window. `initial` (>= 1 frames, the guess, e.g. the chain), `stamps` (increasing), `links`
/// (links[j] joins frame j to j + 1, size n - 1), `headings` (filter yaw per frame, optional), `fixes`
/// (those not bracketed by two frames of the window are ignored), `lever_arm_car` (antenna in the car
/// frame). With `hold_first` the first frame is not moved. Throws OptionsError on mismatched sizes.
ChainSmootherResult smooth_chain(std::span<const Pose2> initial, std::span<const double> stamps,
                                 std::span<const ChainLink> links,
                                 std::span<const std::optional<double>> headings,
                                 std::span<const ChainFix> fixes, Vec2 lever_arm_car, bool hold_first,
                                 const ChainSmootherOptions& options = {});

}  // namespace perennial::mapping

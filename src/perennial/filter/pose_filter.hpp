#pragma once
// The localization Kalman filter of the paper (sections III-C and V): prediction by odometry at 50 Hz,
// measurement by a scan-matched pose (localization) or by the RTK-GPS antenna position (ground truth).
//
// State (5): [x, y, yaw, k, b]
//   x, y   position of the car origin in the map (local ENU) frame [m]
//   yaw    heading of the car, counter-clockwise from east [rad]
//   k      scale factor of the odometry distance (true ds = k * measured ds): tyre radius and pressure [-]
//   b      residual gyro z bias (true dyaw = measured dyaw - b * dt) [rad/s]
// k and b are what makes odometry drift systematically; with GPS or matches they become observable once
// the car moves and turns. Either can be frozen by option (zero variance: it stays at 1 or 0).
#include <Eigen/Core>

#include "perennial/core/pose2.hpp"

namespace perennial::filter {

struct PoseFilterOptions {
  // Process noise: variances grow in proportion to the distance and rotation of each step (and to time
  // for the gyro), so the total over a path does not depend on the step rate.
  double distance_noise_m2_per_m = 0.01 * 0.01;  ///< var of ds per metre travelled (1 cm/sqrt(m)) [m^2/m]
  double lateral_noise_m2_per_m = 0.01 * 0.01;   ///< var of side slip per metre (1 cm/sqrt(m)) [m^2/m]
  double yaw_noise_rad2_per_m = 0.002 * 0.002;   ///< var of dyaw per metre travelled [rad^2/m]
  double yaw_noise_rad2_per_rad = 0.01 * 0.01;   ///< var of dyaw per radian turned (1 % scale) [rad^2/rad]
  double yaw_noise_rad2_per_s = 0.001 * 0.001;   ///< gyro angle random walk [rad^2/s]
  /// Estimate the distance scale factor k (else it stays at 1).
  bool estimate_speed_scale = true;
  double speed_scale_initial_sigma = 0.01;       ///< [-] (1 %)
  double speed_scale_noise_per_m = 1e-4 * 1e-4;  ///< random walk of k [1/m]
  /// Estimate the residual gyro bias b (else it stays at 0).
  bool estimate_gyro_bias = true;
  double gyro_bias_initial_sigma_rad_s = 0.002;      ///< [rad/s] (~0.1 deg/s)
  double gyro_bias_noise_rad2_per_s3 = 1e-6 * 1e-6;  ///< random walk of b [rad^2/s^3]
  /// Chi-square gate on the Mahalanobis distance of each update: an update whose d^2 exceeds the
  /// quantile of this probability (dof = measurement size) is rejected. 0 disables the gate.
  double gate_probability = 0.0;

  /// Throws perennial::OptionsError when a value is out of range.
  void validate() const;
};

/// Result of one measurement update.
template <int N>
struct UpdateResult {
  Eigen::Matrix<double, N, 1> innovation = Eigen::Matrix<double, N, 1>::Zero();  ///< z - h(x), angle wrapped
  Eigen::Matrix<double, N, N> innovation_covariance = Eigen::Matrix<double, N, N>::Zero();  ///< H P H^T + R
  double mahalanobis2 = 0.0;  ///< innovation^T S^-1 innovation
  double gate = 0.0;          ///< threshold on mahalanobis2 used (0: no gate)
  bool accepted = false;      ///< false: rejected by the gate, the state is unchanged
};
using PoseUpdate = UpdateResult<3>;
using PositionUpdate = UpdateResult<2>;

class PoseFilter {
 public:
  static constexpr int kStateSize = 5;
  using State = Eigen::Matrix<double, kStateSize, 1>;
  using Covariance = Eigen::Matrix<double, kStateSize, kStateSize>;

  explicit PoseFilter(const PoseFilterOptions& options = {});

  /// Starts (or restarts) at a pose with its covariance (x, y, yaw); k = 1 and b = 0 with the initial
  /// sigmas of the options.
  void initialize(const Pose2& pose, const Eigen::Matrix3d& pose_covariance);
  /// Full-state start, e.g. to carry k and b over from a previous run.
  void initialize(const State& state, const Covariance& covariance);
  /// Back to the uninitialized state.
  void reset();
  [[nodiscard]] bool initialized() const { return initialized_; }

  /// Odometry prediction over one step: measured distance ds [m], heading change dyaw [rad], duration dt [s].
  void predict(double ds, double dyaw, double dt);
  /// Widens the pose's covariance by `q` (x, y, yaw; symmetric positive semi-definite): a prediction
  /// made without odometry (a guessed motion) is this much less certain.
  void add_pose_noise(const Eigen::Matrix3d& q);
  /// Scan-matched pose of the car in the map frame, with its covariance (x, y, yaw).
  PoseUpdate update_pose(const Pose2& z, const Eigen::Matrix3d& R);
  /// GPS antenna position in the map frame with its covariance; lever_arm_car is the antenna position in
  /// the car frame [m] (x forward, y left).
  PositionUpdate update_position(const Vec2& antenna_xy, const Eigen::Matrix2d& R, const Vec2& lever_arm_car);

  [[nodiscard]] Pose2 pose() const { return {x_(0), x_(1), x_(2)}; }
  [[nodiscard]] Eigen::Matrix3d pose_covariance() const { return P_.topLeftCorner<3, 3>(); }
  [[nodiscard]] double speed_scale() const { return x_(3); }
  [[nodiscard]] double gyro_bias() const { return x_(4); }
  [[nodiscard]] const State& state() const { return x_; }
  [[nodiscard]] const Covariance& covariance() const { return P_; }
  [[nodiscard]] const PoseFilterOptions& options() const { return options_; }

 private:
  template <int N>
  UpdateResult<N> update(const Eigen::Matrix<double, N, 1>& innovation,
                         const Eigen::Matrix<double, N, kStateSize>& H, const Eigen::Matrix<double, N, N>& R);
  void require_initialized(const char* what) const;

  PoseFilterOptions options_;
  double gate_pose_ = 0.0;  // chi-square thresholds for 3 and 2 dof (0: no gate)
  double gate_position_ = 0.0;
  bool initialized_ = false;
  State x_ = State::Zero();
  Covariance P_ = Covariance::Zero();
};

}  // namespace perennial::filter

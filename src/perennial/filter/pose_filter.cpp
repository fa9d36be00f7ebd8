#include "perennial/filter/pose_filter.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "perennial/core/error.hpp"
#include "perennial/filter/chi_square.hpp"

namespace perennial::filter {

void PoseFilterOptions::validate() const {
  const double noises[] = {
      distance_noise_m2_per_m, lateral_noise_m2_per_m,        yaw_noise_rad2_per_m,
      yaw_noise_rad2_per_rad,  yaw_noise_rad2_per_s,          speed_scale_initial_sigma,
      speed_scale_noise_per_m, gyro_bias_initial_sigma_rad_s, gyro_bias_noise_rad2_per_s3};
  for (const double v : noises)
    if (!(v >= 0.0) || !std::isfinite(v))
      throw OptionsError("pose filter: noise values must be finite and >= 0");
  if (!(gate_probability >= 0.0 && gate_probability < 1.0))
    throw OptionsError(
        fmt::format("pose filter: gate_probability must be in [0, 1), got {}", gate_probability));
}

PoseFilter::PoseFilter(const PoseFilterOptions& options) : options_(options) {
  options_.validate();
  if (options_.gate_probability > 0.0) {
    gate_pose_ = chi_square_quantile(options_.gate_probability, 3);
    gate_position_ = chi_square_quantile(options_.gate_probability, 2);
  }
}

void PoseFilter::initialize(const Pose2& pose, const Eigen::Matrix3d& pose_covariance) {
  State x;
  x << pose.x, pose.y, normalize_angle(pose.yaw), 1.0, 0.0;
  Covariance P = Covariance::Zero();
  P.topLeftCorner<3, 3>() = pose_covariance;
  if (options_.estimate_speed_scale)
    P(3, 3) = options_.speed_scale_initial_sigma * options_.speed_scale_initial_sigma;
  if (options_.estimate_gyro_bias)
    P(4, 4) = options_.gyro_bias_initial_sigma_rad_s * options_.gyro_bias_initial_sigma_rad_s;
  initialize(x, P);
}

void PoseFilter::initialize(const State& state, const Covariance& covariance) {
  if (!state.allFinite() || !covariance.allFinite())
    throw InputError("pose filter: non-finite initial state");
  x_ = state;
  x_(2) = normalize_angle(x_(2));
  P_ = 0.5 * (covariance + covariance.transpose());
  initialized_ = true;
}

void PoseFilter::reset() {
  initialized_ = false;
  x_.setZero();
  P_.setZero();
}

void PoseFilter::require_initialized(const char* what) const {
  if (!initialized_) throw OptionsError(fmt::format("pose filter: {} before initialize()", what));
}

void PoseFilter::predict(double ds_measured, double dyaw_measured, double dt) {
  require_initialized("predict");
  if (!std::isfinite(ds_measured) || !std::isfinite(dyaw_measured) || !(dt >= 0.0) || !std::isfinite(dt))
    throw InputError(fmt::format("pose filter: bad odometry increment ds={} dyaw={} dt={}", ds_measured,
                                 dyaw_measured, dt));
  const double k = x_(3), b = x_(4);
  const double ds = k * ds_measured;
  const double dyaw = dyaw_measured - b * dt;
  const double yaw_mid = x_(2) + 0.5 * dyaw;  // midpoint model, as the odometry integrator
  const double c = std::cos(yaw_mid), s = std::sin(yaw_mid);

  Covariance F = Covariance::Identity();  // d f / d state
  F(0, 2) = -ds * s;
  F(0, 3) = ds_measured * c;
  F(0, 4) = 0.5 * ds * s * dt;
  F(1, 2) = ds * c;
  F(1, 3) = ds_measured * s;
  F(1, 4) = -0.5 * ds * c * dt;
  F(2, 4) = -dt;

  // Noise inputs: distance error, heading-change error and side slip, each with a variance proportional
  // to what the step travelled / turned / lasted.
  Eigen::Matrix<double, kStateSize, 3> G = Eigen::Matrix<double, kStateSize, 3>::Zero();
  G.col(0) << c, s, 0.0, 0.0, 0.0;
  G.col(1) << -0.5 * ds * s, 0.5 * ds * c, 1.0, 0.0, 0.0;
  G.col(2) << -s, c, 0.0, 0.0, 0.0;
  const double dist = std::abs(ds_measured);
  const Eigen::Vector3d q(options_.distance_noise_m2_per_m * dist,
                          options_.yaw_noise_rad2_per_m * dist +
                              options_.yaw_noise_rad2_per_rad * std::abs(dyaw_measured) +
                              options_.yaw_noise_rad2_per_s * dt,
                          options_.lateral_noise_m2_per_m * dist);

  x_(0) += ds * c;
  x_(1) += ds * s;
  x_(2) = normalize_angle(x_(2) + dyaw);
  P_ = F * P_ * F.transpose() + G * q.asDiagonal() * G.transpose();
  if (options_.estimate_speed_scale) P_(3, 3) += options_.speed_scale_noise_per_m * dist;
  if (options_.estimate_gyro_bias) P_(4, 4) += options_.gyro_bias_noise_rad2_per_s3 * dt;
  P_ = 0.5 * (P_ + P_.transpose());
}

void PoseFilter::add_pose_noise(const Eigen::Matrix3d& q) {
  require_initialized("add_pose_noise");
  if (!q.allFinite() || q.diagonal().minCoeff() < 0.0)
    throw InputError("pose filter: pose noise must be finite with a non-negative diagonal");
  P_.topLeftCorner<3, 3>() += 0.5 * (q + q.transpose());
}

template <int N>
UpdateResult<N> PoseFilter::update(const Eigen::Matrix<double, N, 1>& innovation,
                                   const Eigen::Matrix<double, N, kStateSize>& H,
                                   const Eigen::Matrix<double, N, N>& R) {
  if (!R.allFinite() || !innovation.allFinite()) throw InputError("pose filter: non-finite measurement");
  UpdateResult<N> r;
  r.innovation = innovation;
  r.innovation_covariance = H * P_ * H.transpose() + R;
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(r.innovation_covariance);
  if (llt.info() != Eigen::Success)
    throw InputError("pose filter: innovation covariance is not positive definite");
  r.mahalanobis2 = innovation.dot(llt.solve(innovation));
  r.gate = N == 3 ? gate_pose_ : gate_position_;
  if (r.gate > 0.0 && r.mahalanobis2 > r.gate) return r;  // rejected: state unchanged

  const Eigen::Matrix<double, kStateSize, N> K =
      llt.solve(H * P_).transpose();  // P H^T S^-1 (S, P symmetric)
  x_ += K * innovation;
  x_(2) = normalize_angle(x_(2));
  // Joseph form: stays symmetric positive semi-definite despite rounding.
  const Covariance I_KH = Covariance::Identity() - K * H;
  P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  r.accepted = true;
  return r;
}

PoseUpdate PoseFilter::update_pose(const Pose2& z, const Eigen::Matrix3d& R) {
  require_initialized("update_pose");
  const Eigen::Vector3d innovation(z.x - x_(0), z.y - x_(1), normalize_angle(z.yaw - x_(2)));
  Eigen::Matrix<double, 3, kStateSize> H = Eigen::Matrix<double, 3, kStateSize>::Zero();
  H.leftCols<3>().setIdentity();
  return update<3>(innovation, H, R);
}

PositionUpdate PoseFilter::update_position(const Vec2& antenna_xy, const Eigen::Matrix2d& R,
                                           const Vec2& lever_arm_car) {
  require_initialized("update_position");
  const double c = std::cos(x_(2)), s = std::sin(x_(2));
  // h = p + R(yaw) * lever_arm: the antenna, not the car origin, is what the GPS measures.
  const Eigen::Vector2d h(x_(0) + c * lever_arm_car.x - s * lever_arm_car.y,
                          x_(1) + s * lever_arm_car.x + c * lever_arm_car.y);
  const Eigen::Vector2d innovation(antenna_xy.x - h(0), antenna_xy.y - h(1));
  Eigen::Matrix<double, 2, kStateSize> H = Eigen::Matrix<double, 2, kStateSize>::Zero();
  H(0, 0) = 1.0;
  H(1, 1) = 1.0;
  H(0, 2) = -s * lever_arm_car.x - c * lever_arm_car.y;
  H(1, 2) = c * lever_arm_car.x - s * lever_arm_car.y;
  return update<2>(innovation, H, R);
}

}  // namespace perennial::filter

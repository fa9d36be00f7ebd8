#pragma once
// Odometry of the paper (section III-C): the horizontal speed of the car from the CAN wheel speeds (50 Hz)
// and its yaw rate from the IMU gyro z axis (200 Hz), integrated over time into the odometry pose at the
// rate of the wheel speeds. The increments (ds, dyaw, dt) are the prediction input of the Kalman filter.
#include <cstddef>
#include <deque>
#include <span>
#include <vector>

#include "perennial/core/pose2.hpp"
#include "perennial/filter/timed_pose.hpp"
#include "perennial/sensor/measurements.hpp"

namespace perennial::filter {

struct OdometryOptions {
  enum class SpeedSource { kRearMean, kFrontMean, kAllMean };
  enum class YawRateSource { kGyro, kRearWheels };

  /// Distance between the left and right wheel contact points [m] (Renault Zoe: 1.51 m). Only used when
  /// the yaw rate comes from the wheels.
  double track_width_m = 1.51;
  /// The rear wheels are not steered, so their mean is the speed of the rear-axle midpoint (the car origin
  /// of a bicycle model); the front wheels' mean overestimates it in turns.
  SpeedSource speed_source = SpeedSource::kRearMean;
  /// The gyro is far better than the wheel-speed difference (tyre slip, radius differences).
  YawRateSource yaw_rate_source = YawRateSource::kGyro;
  /// Constant gyro z bias subtracted from every sample [rad/s] (e.g. the mean rate at standstill).
  double gyro_bias_rad_s = 0.0;
  /// A stream interval longer than this is reported as a gap [s]; integration still bridges it.
  double max_gap_s = 0.2;
  /// Readings beyond these are not a car's (a corrupt CAN frame, a gyro fault): an InputError naming the
  /// stream and the time, as a NaN is, rather than a drive that diverges with exit 0.
  double max_wheel_speed_mps = 100.0;
  double max_yaw_rate_rad_s = 20.0;

  /// Throws perennial::OptionsError when a value is out of range.
  void validate() const;
};

/// One odometry increment between two consecutive wheel-speed stamps.
struct OdometryStep {
  double stamp0 = 0.0;  ///< start [s]
  double stamp1 = 0.0;  ///< end [s]
  double ds = 0.0;      ///< distance travelled forward (signed) [m]
  double dyaw = 0.0;    ///< heading change [rad]
  /// The step bridges a wheel-speed gap (longer than OdometryOptions::max_gap_s): its distance is a guess
  /// from the speeds at its two ends, not a measurement.
  bool bridged = false;
  [[nodiscard]] double dt() const { return stamp1 - stamp0; }
};

/// The increment over an arbitrary time interval (prediction input of the filter).
struct OdometryIncrement {
  double ds = 0.0;                      ///< [m]
  double dyaw = 0.0;                    ///< [rad]
  double dt = 0.0;                      ///< [s]
  double bridged_s = 0.0;               ///< of dt, the time inside bridged steps (no wheel speeds) [s]
  double longest_bridged_step_s = 0.0;  ///< the whole length of the longest bridged step it touches [s]
};

/// What happened while integrating: counts and the gaps of each stream.
struct OdometryReport {
  std::size_t wheel_samples = 0;           ///< wheel-speed samples used
  std::size_t imu_samples = 0;             ///< IMU samples used
  std::size_t duplicate_wheel_stamps = 0;  ///< samples dropped because their stamp repeats the previous one
  std::size_t duplicate_imu_stamps = 0;
  std::size_t steps_without_gyro = 0;  ///< steps integrated by holding the last gyro rate (IMU late/absent)
  std::vector<TimeGap> wheel_gaps;     ///< intervals > max_gap_s between wheel samples
  std::vector<TimeGap> imu_gaps;       ///< intervals > max_gap_s between IMU samples
};

/// Forward speed of the car origin from the four wheel speeds [m/s].
[[nodiscard]] double forward_speed(const sensor::WheelSpeeds& w, const OdometryOptions& options);

/// Streaming integrator. Each stream must be time-ordered (a stamp going backwards throws
/// perennial::InputError naming the stream and the time); the two streams may interleave freely: a step
/// to the wheel stamp t is made once the gyro has reached t (or, if the gyro lags by more than max_gap_s,
/// by holding its last rate). Speed and yaw rate are piecewise linear between their samples, so ds and
/// dyaw are their exact integrals; the pose uses midpoint integration (heading at the middle of the step).
class OdometryIntegrator {
 public:
  explicit OdometryIntegrator(const OdometryOptions& options = {}, const Pose2& initial_pose = {});

  void add(const sensor::WheelSpeeds& w);
  void add(const sensor::ImuSample& s);
  /// Integrates the wheel samples still waiting for the gyro, holding its last rate.
  void finish();

  /// Steps and poses so far (poses[0] is the initial pose at the first wheel stamp; poses[i+1] ends
  /// steps[i]). Streaming users read the entries added since their last look.
  [[nodiscard]] const std::vector<OdometryStep>& steps() const { return steps_; }
  [[nodiscard]] const std::vector<TimedPose>& poses() const { return poses_; }
  [[nodiscard]] const OdometryReport& report() const { return report_; }
  /// Forgets the steps and poses read so far but the last pose (the next step starts from it), so a
  /// streaming user's memory does not grow with the drive: steps() and poses() then hold what comes next.
  void forget_integrated();

 private:
  struct Rate {
    double stamp;
    double value;
  };
  void process_ready(bool force);
  void step_to(const Rate& speed, double wheel_yaw_rate);
  [[nodiscard]] double gyro_integral(double a, double b) const;
  [[nodiscard]] double gyro_rate_at(double t) const;

  OdometryOptions options_;
  Pose2 initial_pose_;
  std::deque<Rate> gyro_;  // bias-corrected gyro z, pruned behind the last step
  struct PendingWheel {
    Rate speed;
    double wheel_yaw_rate;
  };
  std::deque<PendingWheel> pending_;  // wheel samples waiting for the gyro to catch up
  bool have_last_wheel_ = false;      // stamp of the newest wheel sample received
  double last_wheel_stamp_ = 0.0;
  bool have_last_imu_ = false;
  double last_imu_stamp_ = 0.0;
  bool started_ = false;  // the first wheel sample has been integrated (defines poses[0])
  Rate last_speed_{0.0, 0.0};
  double last_wheel_yaw_rate_ = 0.0;
  std::vector<OdometryStep> steps_;
  std::vector<TimedPose> poses_;
  OdometryReport report_;
};

struct OdometryResult {
  std::vector<OdometryStep> steps;
  std::vector<TimedPose> poses;  ///< at every wheel stamp, starting from the initial pose
  OdometryReport report;
};

/// Batch form: feeds both streams to an OdometryIntegrator in time order and finishes it.
[[nodiscard]] OdometryResult integrate_odometry(std::span<const sensor::WheelSpeeds> wheels,
                                                std::span<const sensor::ImuSample> imu,
                                                const OdometryOptions& options = {},
                                                const Pose2& initial_pose = {});

/// The increment over [t0, t1] from a time-ordered list of steps; a step partly inside contributes its
/// fraction (ds and dyaw are linear in time within a step). Parts of [t0, t1] outside the steps add nothing
/// to ds, dyaw; dt is always t1 - t0. Throws perennial::OptionsError when t1 < t0.
[[nodiscard]] OdometryIncrement increment_between(std::span<const OdometryStep> steps, double t0, double t1);

}  // namespace perennial::filter

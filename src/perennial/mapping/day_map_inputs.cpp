#include "perennial/mapping/day_map_inputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "perennial/core/error.hpp"
#include "perennial/filter/trajectory.hpp"
#include "perennial/sensor/dataset/csv_io.hpp"

namespace perennial::mapping {
namespace {

// build_trajectory()'s: a pose this close after the last one kept is a duplicate.
const double kDuplicateS = filter::TrajectoryBuildOptions{}.duplicate_tolerance_s;

bool usable_fix(const sensor::GpsFix& f, bool rtk_only) {
  if (f.quality == sensor::GpsFix::Quality::kNone) return false;
  if (!rtk_only) return true;
  return f.quality == sensor::GpsFix::Quality::kRtkFixed || f.quality == sensor::GpsFix::Quality::kRtkFloat;
}

}  // namespace

DayMapInputs::DayMapInputs(const sensor::DayDataset& day, const filter::GpsFusionOptions& fusion,
                           bool run_filter, bool use_speed_scale)
    : day_(day), options_(fusion) {
  first_pass(run_filter);
  if (!(run_filter && use_speed_scale)) scale_ = 1.0;
  feed_ = std::make_unique<localization::OdometryFeed>(day_.files.wheel_speeds, day_.files.imu,
                                                       options_.odometry);
  if (run_filter) {  // the second run alongside the scans: the same fixes, the same poses
    filter::GpsFusionReport unused;
    fusion_ = std::make_unique<filter::GpsFusionStream>(
        filter::usable_gps_fixes(gps_, day_.georeference(), options_, t_begin_, std::nullopt, unused),
        options_);
  }
}

// The odometry (and the filter on it) once: what must be known before the drive, nothing of it kept.
void DayMapInputs::first_pass(bool run_filter) {
  const std::string where = day_.directory.string();
  // As build_map_from_recording() on the day read whole: the same checks, in its order.
  if (!sensor::CsvStream<sensor::WheelSpeeds>(day_.files.wheel_speeds).next())
    throw InputError(fmt::format("{}: no odometry: the recording has no wheel-speed sample", where));
  if (!sensor::CsvStream<sensor::ImuSample>(day_.files.imu).next())
    throw InputError(fmt::format(
        "{}: no odometry: the recording has no IMU sample (the yaw rate comes from the gyro)", where));
  gps_ = sensor::read_gps_csv(day_.files.gps);
  if (day_.files.true_pose) {  // its rows checked now (time order too: read again after the build)
    sensor::CsvStream<sensor::TruePose> truth(*day_.files.true_pose);
    double last = -std::numeric_limits<double>::infinity();
    while (const auto row = truth.next()) {
      has_truth_ = true;
      if (row->stamp < last)
        throw InputError(fmt::format("{}: the row at t={:.6f} is older than the one before (t={:.6f})",
                                     day_.files.true_pose->string(), row->stamp, last));
      last = std::max(last, row->stamp);
    }
  }
  const auto fail = [&](const std::string& what) {
    return InputError(fmt::format("{}: the odometry+GPS filter could not run: {}", where, what));
  };
  if (run_filter) {
    const auto usable = static_cast<std::size_t>(std::count_if(
        gps_.begin(), gps_.end(), [&](const sensor::GpsFix& f) { return usable_fix(f, options_.rtk_only); }));
    if (usable == 0)
      throw InputError(fmt::format(
          "{}: no GPS fix: the recording holds {} fixes, none {}; the map cannot be geo-referenced "
          "(give --poses FILE to build it from known poses)",
          where, gps_.size(), options_.rtk_only ? "RTK fixed or float" : "usable"));
  }
  localization::OdometryFeed feed(day_.files.wheel_speeds, day_.files.imu, options_.odometry);
  std::unique_ptr<filter::GpsFusionStream> fusion;
  filter::TrajectoryWindow checked;  // the odometry's poses checked as fuse_gps_odometry()'s Trajectory
  std::size_t kept = 0, steps = 0, filtered = 0;
  std::optional<double> last;
  const auto pose = [&](const filter::TimedPose& p) {
    if (run_filter) {
      try {
        checked.push(p);
      } catch (const InputError& e) {
        throw fail(e.what());
      }
      checked.forget_before(p.stamp);
    }
    if (!last || p.stamp - *last > kDuplicateS) ++kept, last = p.stamp, t_end_ = p.stamp;
  };
  // Filter steps: their errors are the filter's, as fuse_gps_odometry() gives them.
  const auto filtering = [&](const auto& step) {
    try {
      step();
    } catch (const InputError& e) {
      throw fail(e.what());
    }
    filtered += fusion->output().size();
    fusion->clear_output();
  };
  localization::OdometryFeed::Chunk chunk;
  while (feed.read(chunk)) {
    if (chunk.first) {
      pose(*chunk.first);
      t_begin_ = chunk.first->stamp;
      if (run_filter) {
        try {
          filter::GpsFusionReport unused;
          fusion = std::make_unique<filter::GpsFusionStream>(
              filter::usable_gps_fixes(gps_, day_.georeference(), options_, t_begin_, std::nullopt, unused),
              options_);
        } catch (const InputError& e) {
          throw fail(e.what());
        }
        filtering([&] { fusion->start(*chunk.first); });
      }
    }
    for (std::size_t i = 0; i < chunk.steps.size(); ++i) {
      pose(chunk.ends[i]);
      if (fusion) filtering([&] { fusion->add(chunk.steps[i], chunk.ends[i]); });
    }
    steps += chunk.steps.size();
  }
  if (run_filter) {
    if (steps == 0) throw fail("GPS fusion: fewer than two wheel-speed samples, no odometry");
    filter::GpsFusionReport counts;
    try {  // the fixes' checks with the odometry's end, and their counts
      (void)filter::usable_gps_fixes(gps_, day_.georeference(), options_, t_begin_, t_end_, counts);
    } catch (const InputError& e) {
      throw fail(e.what());
    }
    filtering([&] { fusion->finish(t_end_); });
    fusion_report_ = fusion->report();
    fusion_report_.fixes_total = counts.fixes_total;
    fusion_report_.fixes_rejected_quality = counts.fixes_rejected_quality;
    fusion_report_.fixes_outside_odometry = counts.fixes_outside_odometry;
    fusion_report_.odometry = feed.report();
    scale_ = fusion->speed_scale();
    if (filtered == 0) throw InputError(fmt::format("{}: the odometry+GPS filter gave no pose", where));
  }
  if (kept < 2) throw InputError(fmt::format("{}: no odometry: fewer than two odometry poses", where));
}

void DayMapInputs::push_odometry(const filter::TimedPose& p) {
  // build_trajectory() of the scaled poses: duplicates dropped, the yaw normalized.
  if (last_odometry_stamp_ && p.stamp - *last_odometry_stamp_ <= kDuplicateS) return;
  last_odometry_stamp_ = p.stamp;
  odometry_.push({p.stamp, Pose2{scale_ * p.pose.x, scale_ * p.pose.y, normalize_angle(p.pose.yaw)}});
}

void DayMapInputs::drain() {
  for (const filter::GpsFusionStream::Output& o : fusion_->output()) {
    rtk_.push(o.pose, &o.covariance);
    variances_.push_back({o.pose.stamp, 0.5 * (o.covariance(0, 0) + o.covariance(1, 1))});
  }
  fusion_->clear_output();
}

void DayMapInputs::advance(double t) {
  while (!odometry_.covers(t) || (fusion_ && !rtk_.covers(t))) {
    if (!feed_->read(chunk_)) {
      odometry_.close();
      if (fusion_ && !rtk_.closed()) {
        fusion_->finish(t_end_);
        drain();
      }
      rtk_.close();
      return;
    }
    if (chunk_.first) {
      push_odometry(*chunk_.first);
      if (fusion_) fusion_->start(*chunk_.first);
    }
    for (std::size_t i = 0; i < chunk_.steps.size(); ++i) {
      push_odometry(chunk_.ends[i]);
      if (fusion_) fusion_->add(chunk_.steps[i], chunk_.ends[i]);
    }
    if (fusion_) drain();
  }
}

Pose2 DayMapInputs::odometry_at(double t) {
  advance(t);
  return *odometry_.at(t, filter::Extrapolation::kClamp);
}

std::optional<Pose2> DayMapInputs::geo_at(double t) {
  advance(t);
  return rtk_.at(t);
}

double DayMapInputs::variance_at(double t) {
  advance(t);
  // Trajectory::bracket() on the poses held, then build-map's interpolation of position_variance.
  if (variances_forgot_ && t < variances_.front().stamp)
    throw std::logic_error(fmt::format("build-map inputs: the variance at t={:.6f} was forgotten", t));
  if (variances_.empty() || !(t >= variances_.front().stamp) || !(t <= variances_.back().stamp)) return 0.0;
  const auto it = std::upper_bound(variances_.begin(), variances_.end(), t,
                                   [](double v, const Variance& p) { return v < p.stamp; });
  if (it == variances_.end()) return variances_.back().value;
  const Variance& lo = *(it - 1);
  const Variance& hi = *it;
  const double u = (t - lo.stamp) / (hi.stamp - lo.stamp);
  return lo.value + u * (hi.value - lo.value);
}

void DayMapInputs::forget_before(double t) {
  floor_ = std::max(floor_, t);
  odometry_.forget_before(floor_);
  rtk_.forget_before(floor_);
  while (variances_.size() >= 2 && variances_[1].stamp <= floor_) {
    variances_.pop_front();
    variances_forgot_ = true;
  }
}

DayMapInputs::TruthErrors DayMapInputs::truth_errors(const std::vector<filter::TimedPose>& poses) const {
  TruthErrors out;
  if (!has_truth_) return out;
  // The oldest stamp still to come from each pose on: the truth is forgotten only behind it.
  std::vector<double> floor(poses.size());
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t i = poses.size(); i-- > 0;) floor[i] = m = std::min(m, poses[i].stamp);
  sensor::CsvStream<sensor::TruePose> csv(*day_.files.true_pose);
  filter::TrajectoryWindow truth;
  std::optional<double> last;
  std::vector<double> pos, yaw;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const filter::TimedPose& p = poses[i];
    while (!truth.covers(p.stamp)) {  // build_trajectory() of the rows, read as far as needed
      const auto row = csv.next();
      if (!row) {
        truth.close();
        break;
      }
      if (last && row->stamp - *last <= kDuplicateS) continue;
      last = row->stamp;
      truth.push({row->stamp, Pose2{row->x, row->y, normalize_angle(row->yaw)}});
    }
    truth.forget_before(floor[i]);
    const auto t = truth.at(p.stamp);
    if (!t) continue;
    pos.push_back(std::hypot(p.pose.x - t->x, p.pose.y - t->y));
    yaw.push_back(std::abs(normalize_angle(p.pose.yaw - t->yaw)));
  }
  if (pos.empty()) return out;
  out.position_m = evaluation::summarize(pos);
  out.yaw_rad = evaluation::summarize(yaw);
  return out;
}

DayMapInputs::Held DayMapInputs::held() const {
  return {odometry_.size(), rtk_.size(), variances_.size(), fusion_ ? fusion_->steps_held() : 0};
}

}  // namespace perennial::mapping

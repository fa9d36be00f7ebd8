#include "perennial/simulation/day_plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "perennial/core/error.hpp"
#include "perennial/simulation/random.hpp"

namespace perennial::simulation {
namespace {

constexpr double kPi = std::numbers::pi;

std::chrono::sys_days to_sys_days(int y, int m, int d) {
  return std::chrono::sys_days{std::chrono::year{y} / std::chrono::month{static_cast<unsigned>(m)} /
                               std::chrono::day{static_cast<unsigned>(d)}};
}

/// European summer time (last Sunday of March to last Sunday of October): UTC+2 in Paris, else UTC+1.
double paris_utc_offset_h(std::chrono::sys_days date) {
  using namespace std::chrono;
  const year_month_day ymd{date};
  const sys_days start{ymd.year() / March / Sunday[last]};
  const sys_days end{ymd.year() / October / Sunday[last]};
  return (date >= start && date < end) ? 2.0 : 1.0;
}

/// Drive times (minutes) of days 2.. : a mix of low, full and medium hours, like the paper's campaign.
constexpr std::array<int, 22> kDriveMinutes = {
    11 * 60,      8 * 60,      17 * 60,      11 * 60 + 30, 14 * 60,      9 * 60,  16 * 60 + 30, 10 * 60 + 45,
    12 * 60,      8 * 60 + 15, 15 * 60,      11 * 60 + 15, 17 * 60 + 30, 10 * 60, 14 * 60 + 30, 8 * 60 + 45,
    11 * 60,      16 * 60,     13 * 60 + 45, 9 * 60 + 30,  10 * 60 + 30, 17 * 60 + 15};

/// Is the vehicle footprint (rectangle) inside the space shrunk by `margin`?
bool inside_space(const VehicleBody& b, const ParkingSpace& sp, double margin) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const double cs = std::cos(sp.yaw), ss = std::sin(sp.yaw);
  for (const double u : {-0.5 * b.length, 0.5 * b.length})
    for (const double v : {-0.5 * b.width, 0.5 * b.width}) {
      const double x = b.center.x + c * u - s * v - sp.center.x;
      const double y = b.center.y + s * u + c * v - sp.center.y;
      const double lu = cs * x + ss * y, lv = -ss * x + cs * y;
      if (std::abs(lu) > 0.5 * sp.length - margin || std::abs(lv) > 0.5 * sp.width - margin) return false;
    }
  return true;
}

float random_paint(std::mt19937_64& rng) {
  const double u = uniform01(rng);
  if (u < 0.25) return static_cast<float>(uniform(rng, 0.70, 0.85));  // white
  if (u < 0.60) return static_cast<float>(uniform(rng, 0.40, 0.55));  // grey / silver
  if (u < 0.80) return static_cast<float>(uniform(rng, 0.05, 0.10));  // black
  return static_cast<float>(uniform(rng, 0.20, 0.40));                // colours
}

VehicleBody random_body(std::mt19937_64& rng) {
  VehicleBody b;
  if (uniform01(rng) < 0.12) {
    b.cls = VehicleClass::kVan;
    b.length = uniform(rng, 4.4, 4.9);
    b.width = uniform(rng, 1.85, 2.0);
    b.height = uniform(rng, 1.8, 2.1);
  } else {
    b.length = uniform(rng, 4.0, 4.8);
    b.width = uniform(rng, 1.7, 1.9);
    b.height = uniform(rng, 1.4, 1.7);
  }
  b.paint_reflectivity = random_paint(rng);
  return b;
}

}  // namespace

double DaySchedule::start_unix_s() const {
  const auto days = to_sys_days(year, month, day_of_month).time_since_epoch().count();
  return static_cast<double>(days) * 86400.0 + minute_of_day * 60.0 + second - utc_offset_h * 3600.0;
}

std::string DaySchedule::local_time_iso() const {
  const int off = static_cast<int>(std::lround(utc_offset_h * 60));
  return fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}{}{:02d}:{:02d}", year, month, day_of_month,
                     minute_of_day / 60, minute_of_day % 60, second, off >= 0 ? '+' : '-', std::abs(off) / 60,
                     std::abs(off) % 60);
}

double occupancy_profile(double hour) {
  static constexpr std::array<std::pair<double, double>, 15> kProfile{{{6.0, 0.03},
                                                                        {7.0, 0.05},
                                                                        {8.0, 0.35},
                                                                        {9.0, 0.75},
                                                                        {10.0, 0.92},
                                                                        {11.0, 0.97},
                                                                        {12.0, 0.90},
                                                                        {13.0, 0.85},
                                                                        {14.0, 0.93},
                                                                        {15.0, 0.88},
                                                                        {16.0, 0.75},
                                                                        {17.0, 0.55},
                                                                        {18.0, 0.30},
                                                                        {19.0, 0.12},
                                                                        {20.0, 0.05}}};
  if (hour <= kProfile.front().first) return kProfile.front().second;
  for (std::size_t i = 1; i < kProfile.size(); ++i)
    if (hour <= kProfile[i].first) {
      const auto [h0, o0] = kProfile[i - 1];
      const auto [h1, o1] = kProfile[i];
      return o0 + (hour - h0) / (h1 - h0) * (o1 - o0);
    }
  return kProfile.back().second;
}

std::vector<DaySchedule> make_schedule(int days, std::uint64_t seed, const std::string& first_date) {
  if (days < 1) throw OptionsError("schedule: days must be >= 1");
  int y = 0, m = 0, d = 0;
  if (std::sscanf(first_date.c_str(), "%d-%d-%d", &y, &m, &d) != 3 || m < 1 || m > 12 || d < 1 || d > 31)
    throw OptionsError(fmt::format("schedule: first date '{}' is not YYYY-MM-DD", first_date));
  using namespace std::chrono;
  sys_days date = to_sys_days(y, m, d);
  if (!year_month_day{date}.ok()) throw OptionsError(fmt::format("schedule: '{}' is not a valid date", first_date));
  std::mt19937_64 rng = make_rng(seed, 0, Stream::kSchedule);
  NormalSampler normal;
  std::vector<DaySchedule> out;
  for (int k = 1; k <= days; ++k) {
    while (weekday{date} == Saturday || weekday{date} == Sunday) date += std::chrono::days{1};
    const year_month_day ymd{date};
    DaySchedule s;
    s.day = k;
    s.year = static_cast<int>(ymd.year());
    s.month = static_cast<int>(static_cast<unsigned>(ymd.month()));
    s.day_of_month = static_cast<int>(static_cast<unsigned>(ymd.day()));
    s.utc_offset_h = paris_utc_offset_h(date);
    const int base = k == 1 ? 7 * 60 + 10 : kDriveMinutes[static_cast<std::size_t>(k - 2) % kDriveMinutes.size()];
    s.minute_of_day = base + static_cast<int>(std::lround(uniform(rng, -8.0, 8.0)));
    s.second = static_cast<int>(uniform(rng, 0.0, 59.99));
    const double occ = occupancy_profile(s.minute_of_day / 60.0) + 0.03 * normal(rng);
    s.occupancy = k == 1 ? uniform(rng, 0.04, 0.08) : std::clamp(occ, 0.03, 0.98);
    out.push_back(s);
    date += std::chrono::days{1};
  }
  return out;
}

DayPlan plan_day(const World& world, const DaySchedule& schedule, std::uint64_t seed) {
  DayPlan plan;
  plan.schedule = schedule;
  plan.space_count = world.spaces.size();
  std::mt19937_64 rng = make_rng(seed, schedule.day, Stream::kParking);
  NormalSampler normal;
  // Which spaces: weighted sampling without replacement (Efraimidis-Spirakis keys u^(1/w)); drivers
  // prefer the central alley (area A) a little.
  const std::size_t n = world.spaces.size();
  const auto taken = static_cast<std::size_t>(std::lround(std::clamp(schedule.occupancy, 0.0, 1.0) * static_cast<double>(n)));
  std::vector<std::pair<double, std::size_t>> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = world.spaces[i].area == "A" ? 1.0 : 0.8;
    keys[i] = {std::pow(std::max(uniform01(rng), 1e-300), 1.0 / w), i};
  }
  std::sort(keys.begin(), keys.end(), std::greater<>());
  std::vector<std::size_t> chosen;
  for (std::size_t k = 0; k < taken; ++k) chosen.push_back(keys[k].second);
  std::sort(chosen.begin(), chosen.end());
  for (const std::size_t i : chosen) {
    const ParkingSpace& sp = world.spaces[i];
    VehicleBody body = random_body(rng);
    if (body.length > sp.length - 0.1) body.length = sp.length - 0.1;
    if (body.width > sp.width - 0.1) body.width = sp.width - 0.1;
    const bool reversed = uniform01(rng) < 0.25;
    const double heading = sp.yaw + (reversed ? kPi : 0.0);
    bool placed = false;
    for (int attempt = 0; attempt < 30 && !placed; ++attempt) {
      const double along = 0.25 * normal(rng), across = 0.12 * normal(rng);
      const double dyaw = std::clamp(0.025 * normal(rng), -0.06, 0.06);
      body.center = {sp.center.x + std::cos(sp.yaw) * along - std::sin(sp.yaw) * across,
                     sp.center.y + std::sin(sp.yaw) * along + std::cos(sp.yaw) * across};
      body.yaw = normalize_angle(heading + dyaw);
      placed = inside_space(body, sp, 0.03);
    }
    if (!placed) {
      body.center = sp.center;
      body.yaw = normalize_angle(heading);
    }
    plan.parked.push_back({sp.id, body});
  }
  // Moving objects: more people around when the lot is busy.
  std::mt19937_64 mrng = make_rng(seed, schedule.day, Stream::kMoving);
  std::vector<const MovingPath*> walks, drives;
  for (const MovingPath& p : world.moving_paths) (p.pedestrian ? walks : drives).push_back(&p);
  if (!walks.empty()) {
    const int count = static_cast<int>(std::lround(uniform(mrng, 1.0, 2.0) + 3.0 * schedule.occupancy));
    for (int k = 0; k < count; ++k) {
      MovingObject o;
      o.path_id = walks[static_cast<std::size_t>(uniform01(mrng) * static_cast<double>(walks.size()))]->id;
      o.pedestrian = true;
      o.speed_mps = uniform(mrng, 1.1, 1.6);
      o.start_offset_m = uniform(mrng, 0.0, 300.0);
      o.radius = uniform(mrng, 0.22, 0.28);
      o.height = uniform(mrng, 1.55, 1.95);
      plan.moving.push_back(o);
    }
  }
  if (!drives.empty()) {
    const int count = (schedule.occupancy > 0.3 ? 1 : 0) + (uniform01(mrng) < 0.4 ? 1 : 0);
    for (int k = 0; k < count; ++k) {
      MovingObject o;
      o.path_id = drives[static_cast<std::size_t>(uniform01(mrng) * static_cast<double>(drives.size()))]->id;
      o.pedestrian = false;
      o.speed_mps = uniform(mrng, 3.0, 4.5);
      o.start_offset_m = uniform(mrng, 0.0, 400.0);
      o.body = random_body(mrng);
      plan.moving.push_back(o);
    }
  }
  return plan;
}

std::vector<Primitive> vehicle_primitives(const VehicleBody& b, std::uint32_t object) {
  std::vector<Primitive> out;
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  auto at = [&](double u, double v) { return Vec2{b.center.x + c * u - s * v, b.center.y + s * u + c * v}; };
  const bool van = b.cls == VehicleClass::kVan;
  const double clearance = van ? 0.20 : 0.16;
  const double belt = van ? 0.95 : 0.55 * b.height + 0.10;  // top of the lower body (bonnet / window line)
  Primitive body = Primitive::box(b.center.x, b.center.y, b.yaw, b.length, b.width, clearance, belt,
                                  Material::kCarPaint, object);
  body.reflectivity = b.paint_reflectivity;
  out.push_back(body);
  const double cabin_len = (van ? 0.78 : 0.55) * b.length;
  const Vec2 cabin_c = at(van ? -0.10 * b.length : -0.08 * b.length, 0.0);
  Primitive cabin = Primitive::box(cabin_c.x, cabin_c.y, b.yaw, cabin_len, b.width - 0.16, belt, b.height,
                                   Material::kGlass, object);
  cabin.reflectivity = 0.12f;
  out.push_back(cabin);
  const double axle = 0.5 * b.length - 0.80;
  for (const double u : {-axle, axle})
    for (const double v : {-(0.5 * b.width - 0.13), 0.5 * b.width - 0.13}) {
      const Vec2 w = at(u, v);
      out.push_back(Primitive::box(w.x, w.y, b.yaw, 0.62, 0.20, 0.0, 0.62, Material::kRubber, object));
    }
  return out;
}

std::vector<Primitive> parked_primitives(const DayPlan& plan, std::uint32_t first_object) {
  std::vector<Primitive> out;
  for (std::size_t i = 0; i < plan.parked.size(); ++i) {
    auto p = vehicle_primitives(plan.parked[i].body, first_object + static_cast<std::uint32_t>(i));
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

MovingScene::MovingScene(const World& world, const std::vector<MovingObject>& objects, std::uint32_t first_object)
    : objects_(objects), first_object_(first_object) {
  for (const MovingObject& o : objects_) {
    const MovingPath* path = nullptr;
    for (const MovingPath& p : world.moving_paths)
      if (p.id == o.path_id) path = &p;
    if (!path) throw OptionsError(fmt::format("moving object on unknown path '{}'", o.path_id));
    RouteSpec spec;
    spec.corner_radius_m = o.pedestrian ? 1.0 : 4.0;
    if (o.pedestrian) {
      spec.waypoints = path->points;
    } else {  // a closed loop, starting mid-segment so every corner is rounded
      const auto& pt = path->points;
      const Vec2 mid{0.5 * (pt[0].x + pt[1].x), 0.5 * (pt[0].y + pt[1].y)};
      spec.waypoints.push_back(mid);
      for (std::size_t k = 1; k < pt.size(); ++k) spec.waypoints.push_back(pt[k]);
      spec.waypoints.push_back(pt[0]);
      spec.waypoints.push_back(mid);
    }
    paths_.push_back(build_nominal_path(spec, 0.1));
    closed_.push_back(!o.pedestrian);
  }
}

MovingScene::Placed MovingScene::pose_at(std::size_t i, double t) const {
  const MovingObject& o = objects_[i];
  const Path& p = paths_[i];
  const double len = p.length();
  double s = o.start_offset_m + o.speed_mps * t;
  if (closed_[i]) {
    s = std::fmod(s, len);
    const PathSample ps = p.at(s);
    return {{ps.x, ps.y}, ps.yaw};
  }
  s = std::fmod(s, 2.0 * len);  // there and back
  const bool back = s > len;
  const PathSample ps = p.at(back ? 2.0 * len - s : s);
  return {{ps.x, ps.y}, back ? ps.yaw + kPi : ps.yaw};
}

double MovingScene::bounding_radius(std::size_t i) const {
  const MovingObject& o = objects_[i];
  return o.pedestrian ? o.radius : 0.5 * std::hypot(o.body.length, o.body.width);
}

std::vector<Primitive> MovingScene::object_primitives(std::size_t i, double t) const {
  const MovingObject& o = objects_[i];
  const Placed pl = pose_at(i, t);
  const auto id = first_object_ + static_cast<std::uint32_t>(i);
  if (o.pedestrian) {
    Primitive body = Primitive::cylinder(pl.center.x, pl.center.y, o.radius, 0.0, o.height, Material::kClothes, id);
    return {body};
  }
  VehicleBody b = o.body;
  // A moving car follows its path with the centre of its footprint.
  b.center = pl.center;
  b.yaw = pl.yaw;
  return vehicle_primitives(b, id);
}

void MovingScene::primitives_at(double t, std::vector<Primitive>& out) const {
  out.clear();
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    auto p = object_primitives(i, t);
    out.insert(out.end(), p.begin(), p.end());
  }
}

}  // namespace perennial::simulation

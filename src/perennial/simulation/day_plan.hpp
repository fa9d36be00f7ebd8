#pragma once
// What changes from one day to the next: the date and time of the drive, how full the lot is (a schedule
// from almost empty on day 1, when the first map is made, to full), which spaces are taken by which
// car or van (a new random placement every day) and the pedestrians and cars moving during the drive.
#include <cstdint>
#include <string>
#include <vector>

#include "perennial/simulation/primitives.hpp"
#include "perennial/simulation/route.hpp"
#include "perennial/simulation/world.hpp"

namespace perennial::simulation {

struct DaySchedule {
  int day = 1;                   ///< 1-based
  int year = 2021, month = 4, day_of_month = 6;
  int minute_of_day = 8 * 60;    ///< local time of the drive start
  int second = 0;
  double utc_offset_h = 2.0;     ///< Europe/Paris (CET +1, CEST +2)
  double occupancy = 0.5;        ///< target share of occupied spaces
  [[nodiscard]] double start_unix_s() const;
  [[nodiscard]] std::string local_time_iso() const;  ///< e.g. 2021-04-06T08:00:00+02:00
};

/// Occupancy of the lot as a function of the local hour (a working-day profile, 0..1).
double occupancy_profile(double hour);

/// `days` weekdays from first_date (YYYY-MM-DD) with drive times mixing low (08:00), full (11:00) and
/// medium (17:00) hours; day 1 is early morning (almost empty lot). Seeded jitter of times and occupancy.
std::vector<DaySchedule> make_schedule(int days, std::uint64_t seed, const std::string& first_date = "2021-04-06");

enum class VehicleClass { kCar, kVan };

/// A car-like object: footprint centre, heading, size; reflectivity of its paint.
struct VehicleBody {
  VehicleClass cls = VehicleClass::kCar;
  Vec2 center;
  double yaw = 0.0;
  double length = 4.3, width = 1.8, height = 1.5;
  float paint_reflectivity = 0.45f;
};

struct ParkedVehicle {
  std::string space_id;
  VehicleBody body;
};

/// A pedestrian walking a path back and forth, or a car looping a closed path, at constant speed.
struct MovingObject {
  std::string path_id;
  bool pedestrian = true;
  double speed_mps = 1.3;
  double start_offset_m = 0.0;  ///< position along the path (or its back-and-forth cycle) at t = 0
  double radius = 0.25, height = 1.75;  ///< pedestrians
  VehicleBody body;                     ///< cars (centre/yaw filled by pose_at)
};

struct DayPlan {
  DaySchedule schedule;
  std::vector<ParkedVehicle> parked;
  std::vector<MovingObject> moving;
  std::size_t space_count = 0;
  [[nodiscard]] double occupancy_share() const {
    return space_count ? static_cast<double>(parked.size()) / static_cast<double>(space_count) : 0.0;
  }
};

/// Parks cars and vans (88 % cars 4.0-4.8 x 1.7-1.9 x 1.4-1.7 m, 12 % vans) in a random subset of the
/// spaces, each with a random offset and yaw that keeps it inside its space; adds moving objects.
DayPlan plan_day(const World& world, const DaySchedule& schedule, std::uint64_t seed);

/// Body (lower box), narrower cabin box on top and four wheels.
std::vector<Primitive> vehicle_primitives(const VehicleBody& body, std::uint32_t object);
/// Ray-casting primitives of the parked vehicles; object ids start at first_object.
std::vector<Primitive> parked_primitives(const DayPlan& plan, std::uint32_t first_object);

/// The moving objects along their paths at time t [s since the drive start].
class MovingScene {
 public:
  MovingScene(const World& world, const std::vector<MovingObject>& objects, std::uint32_t first_object);
  /// Primitives of every moving object at time t.
  void primitives_at(double t, std::vector<Primitive>& out) const;
  [[nodiscard]] std::size_t size() const { return objects_.size(); }
  struct Placed {
    Vec2 center;
    double yaw;
  };
  /// Footprint centre and heading of object i at time t.
  [[nodiscard]] Placed pose_at(std::size_t i, double t) const;
  [[nodiscard]] const MovingObject& object(std::size_t i) const { return objects_[i]; }
  /// Primitives of object i at time t (object id first_object + i).
  [[nodiscard]] std::vector<Primitive> object_primitives(std::size_t i, double t) const;
  /// Radius of a vertical cylinder around pose_at(i, t) that holds the object.
  [[nodiscard]] double bounding_radius(std::size_t i) const;

 private:
  std::vector<MovingObject> objects_;
  std::vector<Path> paths_;
  std::vector<bool> closed_;
  std::uint32_t first_object_;
};

}  // namespace perennial::simulation

#include "perennial/sensor/dataset/day_dataset.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>

#include "perennial/core/error.hpp"
#include "perennial/io/regular_file.hpp"
#include "perennial/sensor/dataset/csv_io.hpp"

namespace perennial::sensor {
namespace {

constexpr int kFormatVersion = 1;

struct Reader {
  std::string file;
  YAML::Node child(const YAML::Node& node, const std::string& key, const std::string& where) const {
    // operator[] of a scalar or a sequence throws YAML::BadSubscript (found by fuzzing: "rosbag2_").
    if (node.IsScalar() || node.IsSequence())
      throw InputError(fmt::format("{}:{}: '{}' is not a map of keys", file, node.Mark().line + 1,
                                   where.empty() ? "the document" : where.substr(0, where.size() - 1)));
    const YAML::Node n = node[key];
    if (!n) throw InputError(fmt::format("{}: missing key '{}{}'", file, where, key));
    return n;
  }
  template <typename T>
  T get(const YAML::Node& node, const std::string& key, const std::string& where = "") const {
    const YAML::Node n = child(node, key, where);
    try {
      T value = n.as<T>();
      if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(value))
          throw InputError(fmt::format("{}: key '{}{}' is not finite", file, where, key));
      }
      return value;
    } catch (const YAML::Exception& e) {
      throw InputError(fmt::format("{}:{}: key '{}{}': {}", file, n.Mark().line + 1, where, key, e.msg));
    }
  }
  Extrinsics extrinsics(const YAML::Node& node, const std::string& key) const {
    const YAML::Node n = child(node, key, "");
    const std::string w = key + ".";
    return {get<double>(n, "x_m", w),      get<double>(n, "y_m", w),       get<double>(n, "z_m", w),
            get<double>(n, "roll_rad", w), get<double>(n, "pitch_rad", w), get<double>(n, "yaw_rad", w)};
  }
};

void emit_extrinsics(YAML::Emitter& out, const char* key, const Extrinsics& e) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "x_m" << YAML::Value << e.x << YAML::Key << "y_m" << YAML::Value << e.y;
  out << YAML::Key << "z_m" << YAML::Value << e.z << YAML::Key << "roll_rad" << YAML::Value << e.roll;
  out << YAML::Key << "pitch_rad" << YAML::Value << e.pitch << YAML::Key << "yaw_rad" << YAML::Value << e.yaw;
  out << YAML::EndMap;
}

}  // namespace

DayDataset load_day_dataset(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "dataset.yaml";
  Reader r{file.string()};
  YAML::Node root;
  io::require_regular_file(file, "dataset manifest");
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw InputError(fmt::format("{}: cannot open", r.file));
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}:{}: {}", r.file, e.mark.line + 1, e.msg));
  }
  if (r.get<std::string>(root, "format") != "perennial-day")
    throw InputError(fmt::format("{}: 'format' is not perennial-day", r.file));
  if (const int v = r.get<int>(root, "version"); v != kFormatVersion)
    throw InputError(fmt::format("{}: unsupported version {} (expected {})", r.file, v, kFormatVersion));
  DayDataset d;
  d.directory = dir;
  d.day = r.get<int>(root, "day");
  d.local_time = r.get<std::string>(root, "local_time");
  d.start_time_unix_s = r.get<double>(root, "start_time_unix_s");
  d.end_time_unix_s = r.get<double>(root, "end_time_unix_s");
  if (!(d.end_time_unix_s >= d.start_time_unix_s))
    throw InputError(fmt::format("{}: end_time_unix_s is before start_time_unix_s", r.file));
  d.simulated = root["simulated"] ? r.get<bool>(root, "simulated") : false;
  const YAML::Node geo = r.child(root, "georeference", "");
  d.origin = {r.get<double>(geo, "latitude_deg", "georeference."),
              r.get<double>(geo, "longitude_deg", "georeference."),
              r.get<double>(geo, "altitude_m", "georeference.")};
  const YAML::Node cal = r.child(root, "calibration", "");
  d.T_car_lidar = r.extrinsics(cal, "T_car_lidar");
  d.T_car_imu = r.extrinsics(cal, "T_car_imu");
  const YAML::Node ant = r.child(cal, "gps_antenna_car", "calibration.");
  d.gps_antenna_car_m = {r.get<double>(ant, "x_m", "gps_antenna_car."),
                         r.get<double>(ant, "y_m", "gps_antenna_car."),
                         r.get<double>(ant, "z_m", "gps_antenna_car.")};
  const YAML::Node veh = r.child(root, "vehicle", "");
  const std::string vw = "vehicle.";
  d.vehicle = {r.get<double>(veh, "wheelbase_m", vw), r.get<double>(veh, "track_m", vw),
               r.get<double>(veh, "length_m", vw),    r.get<double>(veh, "width_m", vw),
               r.get<double>(veh, "height_m", vw),    r.get<double>(veh, "rear_overhang_m", vw)};
  if (!(d.vehicle.wheelbase_m > 0.0 && d.vehicle.track_m > 0.0))
    throw InputError(fmt::format("{}: vehicle wheelbase_m and track_m must be positive", r.file));
  const YAML::Node s = r.child(root, "sensors", "");
  const std::string sw = "sensors.";
  SensorSpec& sp = d.sensors;
  sp.wheel_speed_rate_hz = r.get<double>(s, "wheel_speed_rate_hz", sw);
  sp.imu_rate_hz = r.get<double>(s, "imu_rate_hz", sw);
  sp.gps_rate_hz = r.get<double>(s, "gps_rate_hz", sw);
  sp.lidar_rpm = r.get<double>(s, "lidar_rpm", sw);
  sp.wheel_speed_resolution_mps = r.get<double>(s, "wheel_speed_resolution_mps", sw);
  sp.wheel_speed_scale_sigma = r.get<double>(s, "wheel_speed_scale_sigma", sw);
  sp.gyro_noise_density_radps_rthz = r.get<double>(s, "gyro_noise_density_radps_rthz", sw);
  sp.gyro_bias_sigma_radps = r.get<double>(s, "gyro_bias_sigma_radps", sw);
  sp.gyro_bias_random_walk_radps_rts = r.get<double>(s, "gyro_bias_random_walk_radps_rts", sw);
  sp.gps_sigma_horizontal_m = r.get<double>(s, "gps_sigma_horizontal_m", sw);
  sp.gps_sigma_vertical_m = r.get<double>(s, "gps_sigma_vertical_m", sw);
  sp.lidar_range_noise_m = r.get<double>(s, "lidar_range_noise_m", sw);
  sp.lidar_max_range_m = r.get<double>(s, "lidar_max_range_m", sw);
  const YAML::Node f = r.child(root, "files", "");
  auto file_of = [&](const char* key) {
    const std::filesystem::path p = dir / r.get<std::string>(f, key, "files.");
    if (!std::filesystem::exists(p))
      throw InputError(fmt::format("{}: files.{} names '{}', which does not exist", r.file, key, p.string()));
    return p;
  };
  d.files.lidar_pcap = file_of("lidar_pcap");
  d.files.wheel_speeds = file_of("wheel_speeds");
  d.files.imu = file_of("imu");
  d.files.gps = file_of("gps");
  if (f["true_pose"]) d.files.true_pose = file_of("true_pose");
  return d;
}

void write_day_dataset(const DayDataset& d) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::Comment("perennial day dataset. Stamps of every recording are absolute UNIX time [s].");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "perennial-day";
  out << YAML::Key << "version" << YAML::Value << kFormatVersion;
  out << YAML::Key << "day" << YAML::Value << d.day;
  out << YAML::Key << "local_time" << YAML::Value << d.local_time;
  out << YAML::Key << "start_time_unix_s" << YAML::Value << d.start_time_unix_s;
  out << YAML::Key << "end_time_unix_s" << YAML::Value << d.end_time_unix_s;
  out << YAML::Key << "simulated" << YAML::Value << d.simulated;
  out << YAML::Key << "georeference" << YAML::Comment("ENU frame tangent here: x east, y north, z up [m]");
  out << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "latitude_deg" << YAML::Value << d.origin.latitude_deg;
  out << YAML::Key << "longitude_deg" << YAML::Value << d.origin.longitude_deg;
  out << YAML::Key << "altitude_m" << YAML::Value << d.origin.altitude_m << YAML::EndMap;
  out << YAML::Key << "calibration"
      << YAML::Comment(
             "car frame: rear-axle centre on the ground, x forward, y left, z up; R = Rz(yaw) Ry(pitch) "
             "Rx(roll)");
  out << YAML::Value << YAML::BeginMap;
  emit_extrinsics(out, "T_car_lidar", d.T_car_lidar);
  emit_extrinsics(out, "T_car_imu", d.T_car_imu);
  out << YAML::Key << "gps_antenna_car" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "x_m" << YAML::Value << d.gps_antenna_car_m.x << YAML::Key << "y_m" << YAML::Value
      << d.gps_antenna_car_m.y << YAML::Key << "z_m" << YAML::Value << d.gps_antenna_car_m.z << YAML::EndMap;
  out << YAML::EndMap;
  out << YAML::Key << "vehicle" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "wheelbase_m" << YAML::Value << d.vehicle.wheelbase_m;
  out << YAML::Key << "track_m" << YAML::Value << d.vehicle.track_m;
  out << YAML::Key << "length_m" << YAML::Value << d.vehicle.length_m;
  out << YAML::Key << "width_m" << YAML::Value << d.vehicle.width_m;
  out << YAML::Key << "height_m" << YAML::Value << d.vehicle.height_m;
  out << YAML::Key << "rear_overhang_m" << YAML::Value << d.vehicle.rear_overhang_m << YAML::EndMap;
  const SensorSpec& s = d.sensors;
  out << YAML::Key << "sensors" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "wheel_speed_rate_hz" << YAML::Value << s.wheel_speed_rate_hz;
  out << YAML::Key << "imu_rate_hz" << YAML::Value << s.imu_rate_hz;
  out << YAML::Key << "gps_rate_hz" << YAML::Value << s.gps_rate_hz;
  out << YAML::Key << "lidar_rpm" << YAML::Value << s.lidar_rpm;
  out << YAML::Key << "wheel_speed_resolution_mps" << YAML::Value << s.wheel_speed_resolution_mps;
  out << YAML::Key << "wheel_speed_scale_sigma" << YAML::Value << s.wheel_speed_scale_sigma;
  out << YAML::Key << "gyro_noise_density_radps_rthz" << YAML::Value << s.gyro_noise_density_radps_rthz;
  out << YAML::Key << "gyro_bias_sigma_radps" << YAML::Value << s.gyro_bias_sigma_radps;
  out << YAML::Key << "gyro_bias_random_walk_radps_rts" << YAML::Value << s.gyro_bias_random_walk_radps_rts;
  out << YAML::Key << "gps_sigma_horizontal_m" << YAML::Value << s.gps_sigma_horizontal_m;
  out << YAML::Key << "gps_sigma_vertical_m" << YAML::Value << s.gps_sigma_vertical_m;
  out << YAML::Key << "lidar_range_noise_m" << YAML::Value << s.lidar_range_noise_m;
  out << YAML::Key << "lidar_max_range_m" << YAML::Value << s.lidar_max_range_m << YAML::EndMap;
  auto rel = [&](const std::filesystem::path& p) {
    return p.lexically_relative(d.directory).generic_string();
  };
  out << YAML::Key << "files" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "lidar_pcap" << YAML::Value << rel(d.files.lidar_pcap);
  out << YAML::Key << "wheel_speeds" << YAML::Value << rel(d.files.wheel_speeds);
  out << YAML::Key << "imu" << YAML::Value << rel(d.files.imu);
  out << YAML::Key << "gps" << YAML::Value << rel(d.files.gps);
  if (d.files.true_pose) out << YAML::Key << "true_pose" << YAML::Value << rel(*d.files.true_pose);
  out << YAML::EndMap << YAML::EndMap;
  const std::filesystem::path file = d.directory / "dataset.yaml";
  std::ofstream os(file);
  os << out.c_str() << "\n";
  if (!os) throw InputError(fmt::format("{}: cannot write", file.string()));
}

DayRecordings load_day_recordings(const DayDataset& d) {
  DayRecordings r;
  r.wheel_speeds = read_wheel_speeds_csv(d.files.wheel_speeds);
  r.imu = read_imu_csv(d.files.imu);
  r.gps = read_gps_csv(d.files.gps);
  if (d.files.true_pose) r.true_pose = read_true_pose_csv(*d.files.true_pose);
  return r;
}

}  // namespace perennial::sensor

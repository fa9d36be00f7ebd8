# perennial day dataset. Stamps of every recording are absolute UNIX time [s].
format: perennial-day
version: 1
day: 1
local_time: 2021-04-06T07:05:45+02:00
start_time_unix_s: 1617685545
end_time_unix_s: 1617685545.1
simulated: true
georeference:  # ENU frame tangent here: x east, y north, z up [m]
  latitude_deg: 47.2488
  longitude_deg: -1.55
  altitude_m: 40
calibration:  # car frame: rear-axle centre on the ground, x forward, y left, z up; R = Rz(yaw) Ry(pitch) Rx(roll)
  T_car_lidar: {x_m: 0.5, y_m: 0, z_m: 1.85, roll_rad: 0.0035, pitch_rad: -0.006, yaw_rad: 0.0087}
  T_car_imu: {x_m: 1, y_m: 0, z_m: 0.45, roll_rad: 0, pitch_rad: 0, yaw_rad: 0}
  gps_antenna_car: {x_m: 1, y_m: 0, z_m: 1.6}
vehicle:
  wheelbase_m: 2.588
  track_m: 1.511
  length_m: 4.084
  width_m: 1.73
  height_m: 1.562
  rear_overhang_m: 0.656
sensors:
  wheel_speed_rate_hz: 50
  imu_rate_hz: 200
  gps_rate_hz: 1
  lidar_rpm: 600
  wheel_speed_resolution_mps: 0.00277777777778
  wheel_speed_scale_sigma: 0.003
  gyro_noise_density_radps_rthz: 0.000175
  gyro_bias_sigma_radps: 0.001
  gyro_bias_random_walk_radps_rts: 2e-05
  gps_sigma_horizontal_m: 0.015
  gps_sigma_vertical_m: 0.03
  lidar_range_noise_m: 0.015
  lidar_max_range_m: 100
files:
  lidar_pcap: lidar.pcap
  wheel_speeds: wheel_speeds.csv
  imu: imu.csv
  gps: gps.csv
  true_pose: true_pose.csv

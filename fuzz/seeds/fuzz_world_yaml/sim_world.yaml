# perennial world file (docs/world-format.md). Local ENU frame of 'origin' [m]: x east, y north.
format: perennial-world
version: 1
name: perennial default campus parking lot
origin: {latitude_deg: 47.2488, longitude_deg: -1.55, altitude_m: 40}
route:
  waypoints: [[-4.5, -28], [-4.5, -1.5], [147.5, -1.5], [147.5, 19.7], [-7.5, 19.7], [-7.5, -1.5], [144.5, -1.5], [144.5, -28]]
  corner_radius_m: 6
  cruise_speed_mps: 5
  max_lateral_accel_mps2: 1.4
  max_accel_mps2: 0.9
  max_decel_mps2: 1.4
  start_standstill_s: 3
  end_standstill_s: 2
  max_lateral_deviation_m: 0.3
  stops:
    - {s_m: 185, duration_s: 3}
    - {s_m: 460, duration_s: 2}
parking_spaces:
  - {id: A-001, area: A, center: [6.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-002, area: A, center: [8.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-003, area: A, center: [11.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-004, area: A, center: [13.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-005, area: A, center: [16.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-006, area: A, center: [18.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-007, area: A, center: [21.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-008, area: A, center: [23.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-009, area: A, center: [26.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-010, area: A, center: [28.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-011, area: A, center: [31.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-012, area: A, center: [33.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-013, area: A, center: [36.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-014, area: A, center: [38.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-015, area: A, center: [41.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-016, area: A, center: [43.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-017, area: A, center: [46.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-018, area: A, center: [48.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-019, area: A, center: [51.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-020, area: A, center: [53.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-021, area: A, center: [56.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-022, area: A, center: [58.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-023, area: A, center: [61.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-024, area: A, center: [63.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-025, area: A, center: [66.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-026, area: A, center: [68.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-027, area: A, center: [71.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-028, area: A, center: [73.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-029, area: A, center: [76.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-030, area: A, center: [78.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-031, area: A, center: [81.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-032, area: A, center: [83.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-033, area: A, center: [86.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-034, area: A, center: [88.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-035, area: A, center: [91.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-036, area: A, center: [93.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-037, area: A, center: [96.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-038, area: A, center: [98.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-039, area: A, center: [101.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-040, area: A, center: [103.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-041, area: A, center: [106.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-042, area: A, center: [108.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-043, area: A, center: [111.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-044, area: A, center: [113.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-045, area: A, center: [116.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-046, area: A, center: [118.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-047, area: A, center: [121.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-048, area: A, center: [123.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-049, area: A, center: [126.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-050, area: A, center: [128.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-051, area: A, center: [131.25, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-052, area: A, center: [133.75, 5.5], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: A-053, area: A, center: [6.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-054, area: A, center: [8.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-055, area: A, center: [11.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-056, area: A, center: [13.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-057, area: A, center: [16.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-058, area: A, center: [18.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-059, area: A, center: [21.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-060, area: A, center: [23.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-061, area: A, center: [26.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-062, area: A, center: [28.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-063, area: A, center: [31.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-064, area: A, center: [33.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-065, area: A, center: [36.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-066, area: A, center: [38.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-067, area: A, center: [41.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-068, area: A, center: [43.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-069, area: A, center: [46.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-070, area: A, center: [48.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-071, area: A, center: [51.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-072, area: A, center: [53.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-073, area: A, center: [56.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-074, area: A, center: [58.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-075, area: A, center: [61.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-076, area: A, center: [63.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-077, area: A, center: [66.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-078, area: A, center: [68.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-079, area: A, center: [71.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-080, area: A, center: [73.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-081, area: A, center: [76.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-082, area: A, center: [78.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-083, area: A, center: [81.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-084, area: A, center: [83.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-085, area: A, center: [86.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-086, area: A, center: [88.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-087, area: A, center: [91.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-088, area: A, center: [93.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-089, area: A, center: [96.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-090, area: A, center: [98.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-091, area: A, center: [101.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-092, area: A, center: [103.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-093, area: A, center: [106.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-094, area: A, center: [108.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-095, area: A, center: [111.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-096, area: A, center: [113.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-097, area: A, center: [116.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-098, area: A, center: [118.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-099, area: A, center: [121.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-100, area: A, center: [123.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-101, area: A, center: [126.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-102, area: A, center: [128.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-103, area: A, center: [131.25, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: A-104, area: A, center: [133.75, -5.5], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-105, area: B, center: [11.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-106, area: B, center: [13.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-107, area: B, center: [16.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-108, area: B, center: [18.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-109, area: B, center: [21.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-110, area: B, center: [23.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-111, area: B, center: [26.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-112, area: B, center: [28.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-113, area: B, center: [31.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-114, area: B, center: [33.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-115, area: B, center: [36.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-116, area: B, center: [38.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-117, area: B, center: [41.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-118, area: B, center: [43.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-119, area: B, center: [46.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-120, area: B, center: [48.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-121, area: B, center: [51.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-122, area: B, center: [53.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-123, area: B, center: [56.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-124, area: B, center: [58.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-125, area: B, center: [61.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-126, area: B, center: [63.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-127, area: B, center: [66.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-128, area: B, center: [68.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-129, area: B, center: [71.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-130, area: B, center: [73.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-131, area: B, center: [76.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-132, area: B, center: [78.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-133, area: B, center: [81.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-134, area: B, center: [83.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-135, area: B, center: [86.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-136, area: B, center: [88.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-137, area: B, center: [91.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-138, area: B, center: [93.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-139, area: B, center: [96.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-140, area: B, center: [98.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-141, area: B, center: [101.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-142, area: B, center: [103.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-143, area: B, center: [106.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-144, area: B, center: [108.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-145, area: B, center: [111.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-146, area: B, center: [113.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-147, area: B, center: [116.25, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-148, area: B, center: [118.75, 12.7], yaw_deg: -90, length_m: 5, width_m: 2.5}
  - {id: B-149, area: B, center: [11.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-150, area: B, center: [13.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-151, area: B, center: [16.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-152, area: B, center: [18.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-153, area: B, center: [21.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-154, area: B, center: [23.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-155, area: B, center: [26.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-156, area: B, center: [28.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-157, area: B, center: [31.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-158, area: B, center: [33.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-159, area: B, center: [36.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-160, area: B, center: [38.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-161, area: B, center: [41.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-162, area: B, center: [43.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-163, area: B, center: [46.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-164, area: B, center: [48.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-165, area: B, center: [51.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-166, area: B, center: [53.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-167, area: B, center: [56.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-168, area: B, center: [58.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-169, area: B, center: [61.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-170, area: B, center: [63.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-171, area: B, center: [66.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-172, area: B, center: [68.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-173, area: B, center: [71.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-174, area: B, center: [73.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-175, area: B, center: [76.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-176, area: B, center: [78.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-177, area: B, center: [81.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-178, area: B, center: [83.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-179, area: B, center: [86.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-180, area: B, center: [88.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-181, area: B, center: [91.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-182, area: B, center: [93.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-183, area: B, center: [96.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-184, area: B, center: [98.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-185, area: B, center: [101.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-186, area: B, center: [103.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-187, area: B, center: [106.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-188, area: B, center: [108.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-189, area: B, center: [111.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-190, area: B, center: [113.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-191, area: B, center: [116.25, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
  - {id: B-192, area: B, center: [118.75, 23.7], yaw_deg: 90, length_m: 5, width_m: 2.5}
structures:
  - id: kerb-001
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [17.5, 8.125], yaw_deg: 0, length_m: 25, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-002
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [17.5, -8.125], yaw_deg: 0, length_m: 25, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-003
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [43.5, 8.125], yaw_deg: 0, length_m: 25, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-004
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [43.5, -8.125], yaw_deg: 0, length_m: 25, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-005
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [69.5, 8.125], yaw_deg: 0, length_m: 25, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-006
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [69.5, -8.125], yaw_deg: 0, length_m: 25, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-007
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [95.5, 8.125], yaw_deg: 0, length_m: 25, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-008
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [95.5, -8.125], yaw_deg: 0, length_m: 25, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-009
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [121.5, 8.125], yaw_deg: 0, length_m: 25, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-010
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [121.5, -8.125], yaw_deg: 0, length_m: 25, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-011
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [20.5, 26.275], yaw_deg: 0, length_m: 21, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-012
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [42.5, 26.275], yaw_deg: 0, length_m: 21, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-013
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [64.5, 26.275], yaw_deg: 0, length_m: 21, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-014
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [86.5, 26.275], yaw_deg: 0, length_m: 21, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: kerb-015
    kind: kerb
    fixed: false
    material: concrete
    shapes:
      - {type: box, center: [108.5, 26.275], yaw_deg: 0, length_m: 21, width_m: 0.15, z_min_m: 0, z_max_m: 0.14}
  - id: trunk-016
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [11.25, 9.1], radius_m: 0.16446887, z_min_m: 0, z_max_m: 3.34823109}
  - id: canopy-017
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [11.4916015, 9.28035301], radius_m: 2.82766434, z_min_m: 2.94823109, z_max_m: 7.81262393}
  - id: bush-018
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [17.5, 9.1], yaw_deg: 0, length_m: 3.05036342, width_m: 0.9, z_min_m: 0, z_max_m: 1.4}
  - id: trunk-019
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [23.75, 9.1], radius_m: 0.205632582, z_min_m: 0, z_max_m: 2.84199716}
  - id: canopy-020
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [23.8675561, 9.20888526], radius_m: 2.75527272, z_min_m: 2.44199716, z_max_m: 6.95115612}
  - id: bush-021
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [30, 9.1], yaw_deg: 0, length_m: 2.10334174, width_m: 0.9, z_min_m: 0, z_max_m: 0.507413723}
  - id: trunk-022
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [36.25, 9.1], radius_m: 0.16105534, z_min_m: 0, z_max_m: 3.59273171}
  - id: canopy-023
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [36.4426001, 8.82654988], radius_m: 3.13787345, z_min_m: 3.19273171, z_max_m: 7.9560958}
  - id: bush-024
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [42.5, 9.1], yaw_deg: 0, length_m: 3.86488897, width_m: 0.9, z_min_m: 0, z_max_m: 0.773166854}
  - id: trunk-025
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [48.75, 9.1], radius_m: 0.215067628, z_min_m: 0, z_max_m: 3.29893757}
  - id: canopy-026
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [48.6844877, 8.92740281], radius_m: 3.00536646, z_min_m: 2.89893757, z_max_m: 8.10092754}
  - id: bush-027
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [55, 9.1], yaw_deg: 0, length_m: 3.54259262, width_m: 0.9, z_min_m: 0, z_max_m: 1.4}
  - id: trunk-028
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [61.25, 9.1], radius_m: 0.187963656, z_min_m: 0, z_max_m: 2.82790194}
  - id: canopy-029
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [61.4877256, 9.38464972], radius_m: 3.1244258, z_min_m: 2.42790194, z_max_m: 7.26065534}
  - id: bush-030
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [67.5, 9.1], yaw_deg: 0, length_m: 2.72701313, width_m: 0.9, z_min_m: 0, z_max_m: 0.806601052}
  - id: trunk-031
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [73.75, 9.1], radius_m: 0.209155109, z_min_m: 0, z_max_m: 3.2953913}
  - id: canopy-032
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [73.849977, 9.00102325], radius_m: 2.48984135, z_min_m: 2.8953913, z_max_m: 8.147903}
  - id: bush-033
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [80, 9.1], yaw_deg: 0, length_m: 2.10500104, width_m: 0.9, z_min_m: 0, z_max_m: 0.790755389}
  - id: trunk-034
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [86.25, 9.1], radius_m: 0.216451008, z_min_m: 0, z_max_m: 3.00995297}
  - id: canopy-035
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [86.048274, 9.02128831], radius_m: 2.46360006, z_min_m: 2.60995297, z_max_m: 7.94246581}
  - id: bush-036
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [92.5, 9.1], yaw_deg: 0, length_m: 2.12771459, width_m: 0.9, z_min_m: 0, z_max_m: 1.4}
  - id: trunk-037
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [98.75, 9.1], radius_m: 0.151893122, z_min_m: 0, z_max_m: 3.07501352}
  - id: canopy-038
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [99.0278557, 9.36533597], radius_m: 2.63223319, z_min_m: 2.67501352, z_max_m: 8.04500807}
  - id: bush-039
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [105, 9.1], yaw_deg: 0, length_m: 2.51877094, width_m: 0.9, z_min_m: 0, z_max_m: 0.568193137}
  - id: trunk-040
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [111.25, 9.1], radius_m: 0.229971142, z_min_m: 0, z_max_m: 3.33699567}
  - id: canopy-041
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [111.152577, 9.15728493], radius_m: 2.45110241, z_min_m: 2.93699567, z_max_m: 6.97341407}
  - id: bush-042
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [117.5, 9.1], yaw_deg: 0, length_m: 3.62047862, width_m: 0.9, z_min_m: 0, z_max_m: 0.835932637}
  - id: trunk-043
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [123.75, 9.1], radius_m: 0.161148061, z_min_m: 0, z_max_m: 2.9198962}
  - id: canopy-044
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [123.572765, 9.10145408], radius_m: 2.6477577, z_min_m: 2.5198962, z_max_m: 6.85531281}
  - id: trunk-045
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [8.75, -9.1], radius_m: 0.244096013, z_min_m: 0, z_max_m: 3.20656401}
  - id: canopy-046
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [8.76065256, -9.20255007], radius_m: 3.22619308, z_min_m: 2.80656401, z_max_m: 6.83768688}
  - id: trunk-047
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [23.75, -9.1], radius_m: 0.144560414, z_min_m: 0, z_max_m: 3.56494456}
  - id: canopy-048
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [23.7261348, -9.01306857], radius_m: 3.27578903, z_min_m: 3.16494456, z_max_m: 8.00422588}
  - id: bush-049
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [27.75, -9.1], yaw_deg: 0, length_m: 2.5, width_m: 1, z_min_m: 0, z_max_m: 0.66331757}
  - id: trunk-050
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [38.75, -9.1], radius_m: 0.183930723, z_min_m: 0, z_max_m: 3.50219612}
  - id: canopy-051
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [38.555373, -8.80881913], radius_m: 2.94202924, z_min_m: 3.10219612, z_max_m: 8.44248309}
  - id: trunk-052
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [53.75, -9.1], radius_m: 0.160503221, z_min_m: 0, z_max_m: 3.01494501}
  - id: canopy-053
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [54.0313674, -8.92695949], radius_m: 2.72077851, z_min_m: 2.61494501, z_max_m: 6.81152827}
  - id: bush-054
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [57.75, -9.1], yaw_deg: 0, length_m: 2.5, width_m: 1, z_min_m: 0, z_max_m: 0.75299913}
  - id: trunk-055
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [68.75, -9.1], radius_m: 0.207758891, z_min_m: 0, z_max_m: 2.80146427}
  - id: canopy-056
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [68.9214655, -8.83199456], radius_m: 2.70049747, z_min_m: 2.40146427, z_max_m: 7.44419653}
  - id: trunk-057
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [83.75, -9.1], radius_m: 0.189351616, z_min_m: 0, z_max_m: 3.08000132}
  - id: canopy-058
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [83.6967619, -9.00396718], radius_m: 2.97708198, z_min_m: 2.68000132, z_max_m: 7.25744931}
  - id: bush-059
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [87.75, -9.1], yaw_deg: 0, length_m: 2.5, width_m: 1, z_min_m: 0, z_max_m: 0.977611503}
  - id: trunk-060
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [98.75, -9.1], radius_m: 0.225201285, z_min_m: 0, z_max_m: 3.21541087}
  - id: canopy-061
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [98.9887934, -8.80074362], radius_m: 2.94563414, z_min_m: 2.81541087, z_max_m: 6.83469344}
  - id: trunk-062
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [113.75, -9.1], radius_m: 0.240662797, z_min_m: 0, z_max_m: 3.10171307}
  - id: canopy-063
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [113.674529, -9.05563785], radius_m: 3.14311137, z_min_m: 2.70171307, z_max_m: 6.75643798}
  - id: bush-064
    kind: bush
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [117.75, -9.1], yaw_deg: 0, length_m: 2.5, width_m: 1, z_min_m: 0, z_max_m: 0.822929739}
  - id: trunk-065
    kind: tree_trunk
    fixed: true
    material: bark
    shapes:
      - {type: cylinder, center: [128.75, -9.1], radius_m: 0.16718783, z_min_m: 0, z_max_m: 3.52024997}
  - id: canopy-066
    kind: canopy
    fixed: false
    material: foliage
    shapes:
      - {type: ellipsoid, center: [128.605251, -9.08623096], radius_m: 2.75525821, z_min_m: 3.12024997, z_max_m: 8.34830246}
  - id: hedge-067
    kind: wall
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [27, 27.15], yaw_deg: 0, length_m: 34, width_m: 0.9, z_min_m: 0, z_max_m: 1.5}
  - id: hedge-068
    kind: wall
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [64, 27.15], yaw_deg: 0, length_m: 34, width_m: 0.9, z_min_m: 0, z_max_m: 1.5}
  - id: hedge-069
    kind: wall
    fixed: false
    material: foliage
    shapes:
      - {type: box, center: [101, 27.15], yaw_deg: 0, length_m: 34, width_m: 0.9, z_min_m: 0, z_max_m: 1.5}
  - id: light-070
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [20, -9.7], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [20, -9.1], yaw_deg: 90, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-071
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [50, -9.7], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [50, -9.1], yaw_deg: 90, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-072
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [80, -9.7], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [80, -9.1], yaw_deg: 90, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-073
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [110, -9.7], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [110, -9.1], yaw_deg: 90, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-074
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [26, 8.6], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [26, 8], yaw_deg: -90, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-075
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [64, 8.6], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [64, 8], yaw_deg: -90, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-076
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [102, 8.6], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [102, 8], yaw_deg: -90, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-077
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [-10.6, -20], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [-10, -20], yaw_deg: 0, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-078
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [-10.6, 0], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [-10, 0], yaw_deg: 0, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-079
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [-10.6, 20], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [-10, 20], yaw_deg: 0, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-080
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [150.6, -20], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [150, -20], yaw_deg: 180, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-081
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [150.6, 0], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [150, 7.34788079e-17], yaw_deg: 180, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: light-082
    kind: street_light
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [150.6, 12], radius_m: 0.09, z_min_m: 0, z_max_m: 6.5}
      - {type: box, center: [150, 12], yaw_deg: 180, length_m: 1.2, width_m: 0.3, z_min_m: 6.25, z_max_m: 6.5}
  - id: post-083
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [2.5, -9.5], radius_m: 0.06, z_min_m: 0, z_max_m: 2.4}
  - id: post-084
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [137.5, -9.5], radius_m: 0.06, z_min_m: 0, z_max_m: 2.4}
  - id: post-085
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [2.5, 9.5], radius_m: 0.06, z_min_m: 0, z_max_m: 2.4}
  - id: post-086
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [137.5, 9.5], radius_m: 0.06, z_min_m: 0, z_max_m: 2.4}
  - id: post-087
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [7.5, 27], radius_m: 0.06, z_min_m: 0, z_max_m: 2.4}
  - id: post-088
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [122.5, 27], radius_m: 0.06, z_min_m: 0, z_max_m: 2.4}
  - id: post-089
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [56, -13], radius_m: 0.08, z_min_m: 0, z_max_m: 0.95}
  - id: post-090
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [58, -13], radius_m: 0.08, z_min_m: 0, z_max_m: 0.95}
  - id: post-091
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [60, -13], radius_m: 0.08, z_min_m: 0, z_max_m: 0.95}
  - id: post-092
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [62, -13], radius_m: 0.08, z_min_m: 0, z_max_m: 0.95}
  - id: post-093
    kind: post
    fixed: true
    material: metal
    shapes:
      - {type: cylinder, center: [64, -13], radius_m: 0.08, z_min_m: 0, z_max_m: 0.95}
  - id: building-094
    kind: building
    fixed: true
    material: concrete
    shapes:
      - {type: box, center: [27.5, -23], yaw_deg: 0, length_m: 55, width_m: 18, z_min_m: 0, z_max_m: 12}
  - id: building-095
    kind: building
    fixed: true
    material: brick
    shapes:
      - {type: box, center: [102, -22], yaw_deg: 0, length_m: 74, width_m: 16, z_min_m: 0, z_max_m: 9}
  - id: building-096
    kind: building
    fixed: true
    material: concrete
    shapes:
      - {type: box, center: [27.5, 37.5], yaw_deg: 0, length_m: 45, width_m: 13, z_min_m: 0, z_max_m: 10}
  - id: building-097
    kind: building
    fixed: true
    material: concrete
    shapes:
      - {type: box, center: [94, 39], yaw_deg: 0, length_m: 68, width_m: 14, z_min_m: 0, z_max_m: 14}
  - id: building-098
    kind: building
    fixed: true
    material: concrete
    shapes:
      - {type: box, center: [132, 39], yaw_deg: 0, length_m: 8, width_m: 6, z_min_m: 0, z_max_m: 4}
  - id: building-099
    kind: building
    fixed: true
    material: brick
    shapes:
      - {type: box, center: [-25, -2.5], yaw_deg: 0, length_m: 20, width_m: 45, z_min_m: 0, z_max_m: 8}
  - id: building-100
    kind: building
    fixed: true
    material: concrete
    shapes:
      - {type: box, center: [167, -12], yaw_deg: 0, length_m: 26, width_m: 40, z_min_m: 0, z_max_m: 11}
moving_paths:
  - {id: walk-alley-north, kind: pedestrian, points: [[6, 2.65], [134, 2.65]]}
  - {id: walk-alley-south, kind: pedestrian, points: [[6, -2.75], [134, -2.75]]}
  - {id: walk-strip, kind: pedestrian, points: [[4, 9.95], [124, 9.95]]}
  - {id: walk-sidewalk, kind: pedestrian, points: [[0, -11.5], [140, -11.5]]}
  - {id: drive-loop, kind: car_loop, points: [[144.5, 1.3], [-4.5, 1.3], [-4.5, 16.7], [144.5, 16.7]]}

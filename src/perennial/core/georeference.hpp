#pragma once
// The georeference of the local metric frame ("map frame" of the tiles and of every pose): an ENU frame
// tangent at an origin given as WGS84 latitude/longitude/altitude. x = east, y = north, z = up [m].
// Maps of different days and vehicles line up when they share the origin.
#include <memory>

namespace perennial {

struct GeoPoint {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
};

struct EnuPoint {
  double east = 0.0;
  double north = 0.0;
  double up = 0.0;
};

class Georeference {
 public:
  /// Default origin: the Centrale Nantes campus parking lot (where the paper's data were recorded).
  Georeference();
  explicit Georeference(GeoPoint origin);
  Georeference(const Georeference& other);
  Georeference& operator=(const Georeference& other);
  ~Georeference();

  [[nodiscard]] const GeoPoint& origin() const { return origin_; }
  [[nodiscard]] EnuPoint to_local(const GeoPoint& p) const;
  [[nodiscard]] GeoPoint to_geographic(const EnuPoint& p) const;
  /// UTM zone, hemisphere and easting/northing of the origin (for map.yaml and GIS users).
  struct Utm {
    int zone = 0;
    bool northern = true;
    double easting = 0.0;
    double northing = 0.0;
  };
  [[nodiscard]] Utm origin_utm() const;
  /// Builds the georeference whose origin is at a UTM position (altitude given separately).
  static Georeference from_utm(const Utm& utm, double altitude_m);

 private:
  GeoPoint origin_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace perennial

#include "perennial/core/georeference.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>

namespace perennial {

struct Georeference::Impl {
  GeographicLib::LocalCartesian enu;
};

Georeference::Georeference() : Georeference(GeoPoint{47.24880, -1.55000, 40.0}) {}

Georeference::Georeference(GeoPoint origin)
    : origin_(origin),
      impl_(std::make_unique<Impl>(Impl{
          GeographicLib::LocalCartesian(origin.latitude_deg, origin.longitude_deg, origin.altitude_m)})) {}

Georeference::Georeference(const Georeference& other) : Georeference(other.origin_) {}

Georeference& Georeference::operator=(const Georeference& other) {
  if (this != &other) {
    origin_ = other.origin_;
    impl_ = std::make_unique<Impl>(*other.impl_);
  }
  return *this;
}

Georeference::~Georeference() = default;

EnuPoint Georeference::to_local(const GeoPoint& p) const {
  EnuPoint e;
  impl_->enu.Forward(p.latitude_deg, p.longitude_deg, p.altitude_m, e.east, e.north, e.up);
  return e;
}

GeoPoint Georeference::to_geographic(const EnuPoint& p) const {
  GeoPoint g;
  impl_->enu.Reverse(p.east, p.north, p.up, g.latitude_deg, g.longitude_deg, g.altitude_m);
  return g;
}

Georeference::Utm Georeference::origin_utm() const {
  Utm u;
  GeographicLib::UTMUPS::Forward(origin_.latitude_deg, origin_.longitude_deg, u.zone, u.northern, u.easting,
                                 u.northing);
  return u;
}

Georeference Georeference::from_utm(const Utm& utm, double altitude_m) {
  GeoPoint g;
  g.altitude_m = altitude_m;
  GeographicLib::UTMUPS::Reverse(utm.zone, utm.northern, utm.easting, utm.northing, g.latitude_deg,
                                 g.longitude_deg);
  return Georeference(g);
}

}  // namespace perennial

#include "perennial/core/georeference.hpp"

#include <gtest/gtest.h>

namespace perennial {
namespace {

TEST(Georeference, LocalAndGeographicRoundTrip) {
  const Georeference geo;
  const EnuPoint p{123.4, -56.7, 1.5};
  const EnuPoint q = geo.to_local(geo.to_geographic(p));
  EXPECT_NEAR(q.east, p.east, 1e-6);
  EXPECT_NEAR(q.north, p.north, 1e-6);
  EXPECT_NEAR(q.up, p.up, 1e-6);
}

TEST(Georeference, OriginMapsToZeroAndUtmRoundTrips) {
  const Georeference geo(GeoPoint{47.2488, -1.55, 40.0});
  const EnuPoint o = geo.to_local(geo.origin());
  EXPECT_NEAR(o.east, 0.0, 1e-9);
  const auto utm = geo.origin_utm();
  EXPECT_EQ(utm.zone, 30);
  EXPECT_TRUE(utm.northern);
  const Georeference back = Georeference::from_utm(utm, 40.0);
  EXPECT_NEAR(back.origin().latitude_deg, 47.2488, 1e-9);
  EXPECT_NEAR(back.origin().longitude_deg, -1.55, 1e-9);
  Georeference copy = geo;
  copy = back;
  EXPECT_NEAR(copy.to_local(geo.origin()).east, 0.0, 1e-3);
}

}  // namespace
}  // namespace perennial

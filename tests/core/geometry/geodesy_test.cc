#include <random>

#include <gtest/gtest.h>

#include "core/geometry/geodesy.h"

namespace boresight {
namespace {

constexpr double kMillimetre = 1e-3;

double Dms(double deg, double min, double sec) { return DegToRad(deg + min / 60.0 + sec / 3600.0); }

// Golden values: IOGP Publication 373-7-2 (Geomatics Guidance Note 7 part 2, coordinate
// conversions and transformations), example for EPSG method 9602 (geographic/geocentric),
// WGS 84: 53°48'33.820"N, 2°07'46.380"E, h = 73.0 m -> X 3771793.968, Y 140253.342,
// Z 5124304.349 m.
TEST(GeodesyTest, EcefMatchesIogpExample) {
  const Geodetic g{Dms(53, 48, 33.820), Dms(2, 7, 46.380), 73.0};
  const Eigen::Vector3d x = EcefFromGeodetic(g);
  EXPECT_NEAR(x.x(), 3771793.968, kMillimetre);
  EXPECT_NEAR(x.y(), 140253.342, kMillimetre);
  EXPECT_NEAR(x.z(), 5124304.349, kMillimetre);
}

// Same guidance note, example for EPSG method 9836 (geocentric/topocentric): topocentric
// origin 55°N 5°E h 200 m (WGS 84); the point above -> E -189013.869, N -128642.040,
// U -4220.171 m.
TEST(GeodesyTest, LocalEnuMatchesIogpTopocentricExample) {
  const LocalTangentFrame frame(Geodetic{DegToRad(55), DegToRad(5), 200.0});
  const Eigen::Vector3d enu = frame.LocalFromEcef(Eigen::Vector3d(3771793.968, 140253.342, 5124304.349));
  EXPECT_NEAR(enu.x(), -189013.869, kMillimetre);
  EXPECT_NEAR(enu.y(), -128642.040, kMillimetre);
  EXPECT_NEAR(enu.z(), -4220.171, kMillimetre);
}

TEST(GeodesyTest, WellKnownEcefPoints) {
  const Eigen::Vector3d equator = EcefFromGeodetic(Geodetic{0, 0, 0});
  EXPECT_NEAR(equator.x(), 6378137.0, kMillimetre);  // WGS 84 semi-major axis
  const Eigen::Vector3d pole = EcefFromGeodetic(Geodetic{DegToRad(90), 0, 0});
  EXPECT_NEAR(pole.z(), 6356752.314245, kMillimetre);  // WGS 84 semi-minor axis
}

TEST(GeodesyTest, RoundTripsBelowOneMillimetre) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lat(-DegToRad(89), DegToRad(89));
  std::uniform_real_distribution<double> lon(-kPi, kPi);
  std::uniform_real_distribution<double> height(-100.0, 9000.0);
  std::uniform_real_distribution<double> offset(-5000.0, 5000.0);
  for (int i = 0; i < 1000; ++i) {
    const Geodetic g{lat(rng), lon(rng), height(rng)};
    const Geodetic back = GeodeticFromEcef(EcefFromGeodetic(g));
    EXPECT_LT((EcefFromGeodetic(back) - EcefFromGeodetic(g)).norm(), kMillimetre);
    EXPECT_NEAR(back.height_m, g.height_m, kMillimetre);

    const LocalTangentFrame frame(g);
    const Eigen::Vector3d p(offset(rng), offset(rng), offset(rng) / 10);
    EXPECT_LT((frame.LocalFromGeodetic(frame.GeodeticFromLocal(p)) - p).norm(), kMillimetre);
    EXPECT_LT(frame.LocalFromGeodetic(g).norm(), kMillimetre);
  }
}

TEST(GeodesyTest, NedAndEnuAxesAtTheOrigin) {
  const Geodetic origin{DegToRad(37.76), DegToRad(-119.02), 1000.0};
  const LocalTangentFrame frame(origin);
  // At the origin, local (ENU) from nav (NED) is the fixed axis swap.
  const Eigen::Matrix3d r = frame.LocalFromNavRotation(origin.latitude_rad, origin.longitude_rad);
  EXPECT_LT((r - EnuFromNedRotation()).norm(), 1e-12);
  // 1 km east the local-level frames differ by the change of longitude about the Earth's
  // axis, 1 km / (N cos(lat)) with N the prime-vertical radius (~ a within 0.2 %).
  const Geodetic east = frame.GeodeticFromLocal(Eigen::Vector3d(1000, 0, 0));
  const double angle = RotationAngleBetween(
      frame.LocalFromNavRotation(east.latitude_rad, east.longitude_rad), EnuFromNedRotation());
  EXPECT_NEAR(angle, 1000.0 / (6378137.0 * std::cos(origin.latitude_rad)), 1e-6);
}

TEST(GeodesyTest, LocalFromBodyPutsTheNoseAlongTheHeading) {
  const Geodetic origin{DegToRad(40), DegToRad(10), 100.0};
  const LocalTangentFrame frame(origin);
  const Rigid3d local_from_body = frame.LocalFromBody(origin, NavFromBodyRotation(0, 0, DegToRad(90)));
  // Heading 90 deg = east: body x points to local +x (east); body z (down) to local -z.
  EXPECT_LT((local_from_body.rotation * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((local_from_body.rotation * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}

}  // namespace
}  // namespace boresight

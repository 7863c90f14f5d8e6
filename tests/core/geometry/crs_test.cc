// Crs conversions against GeographicLib's published-accuracy UTM, and CachedSmoothMap against
// the exact conversions it models.
#include "core/geometry/crs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/util/error.h"

namespace boresight {
namespace {

// A known UTM coordinate: the leeward-aerial sample's first point, EPSG:32611, against its
// ECEF copy made by PDAL (PROJ), 1 cm files.
TEST(CrsTest, UtmAgreesWithProj) {
  const Crs utm = Crs::FromEpsg(32611);
  const Eigen::Vector3d ecef = utm.EcefFrom(Eigen::Vector3d(320000.34, 4181319.35, 2687.59));
  EXPECT_EQ(utm.utm_zone(), 11);
  EXPECT_TRUE(utm.north());
  // The same point's record in points_ecef.las.
  const Eigen::Vector3d proj(-2452030.8656976963, -4415677.988863611, 3886195.4099422703);
  EXPECT_LT((ecef - proj).norm(), 0.02) << ecef.transpose();
  const Eigen::Vector3d back = utm.FromEcef(ecef);
  EXPECT_LT((back - Eigen::Vector3d(320000.34, 4181319.35, 2687.59)).norm(), 1e-6);
}

TEST(CrsTest, Codes) {
  int epsg = 0;
  EXPECT_TRUE(Crs::ParseEpsgText("epsg:32733", &epsg));
  EXPECT_EQ(epsg, 32733);
  EXPECT_FALSE(Crs::ParseEpsgText("UTM 11N", &epsg));
  EXPECT_FALSE(Crs::ParseEpsgText("EPSG:", &epsg));
  EXPECT_EQ(Crs::FromEpsg(32733).Name(), "WGS 84 / UTM zone 33S (EPSG:32733)");
  EXPECT_THROW(Crs::FromEpsg(26911), Error);
  EXPECT_THROW(Crs::FromEpsg(32661), Error);
}

// Over a 10 km x 10 km x 3 km flight volume, the cached model is within 1e-6 m (1e-11 deg)
// of the exact conversion, both ways.
TEST(CrsTest, CachedSmoothMapMatchesTheExactConversion) {
  const LocalTangentFrame frame(Geodetic{DegToRad(-33.9), DegToRad(18.4), 120.0});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> xy(-5000.0, 5000.0), z(-300.0, 3000.0);
  for (int epsg : {32734, 4979, 4978}) {
    const Crs crs = Crs::FromEpsg(epsg);
    CachedSmoothMap forward = CrsFromLocalMap(frame, crs);
    CachedSmoothMap inverse = LocalFromCrsMap(frame, crs);
    const double tolerance = crs.kind() == Crs::Kind::kGeographic ? 1e-11 : 1e-6;
    double worst = 0.0, worst_back = 0.0;
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector3d local(xy(rng), xy(rng), z(rng));
      const Eigen::Vector3d exact = crs.FromGeodetic(frame.GeodeticFromLocal(local));
      const Eigen::Vector3d fast = forward(local);
      const double horizontal = (fast - exact).cwiseAbs().head<2>().maxCoeff();
      const double height_m = std::abs(fast.z() - exact.z());
      const double back_m = (inverse(exact) - local).norm();
      ASSERT_TRUE(std::isfinite(horizontal + height_m + back_m)) << epsg;
      worst = std::max({worst, horizontal, height_m * (tolerance / 1e-6)});
      worst_back = std::max(worst_back, back_m);
    }
    EXPECT_LT(worst, tolerance) << epsg;
    EXPECT_LT(worst_back, 1e-6) << epsg;
    std::printf("EPSG:%d: %zu cells, worst %.3g, back %.3g m\n", epsg, forward.cells(), worst,
                worst_back);
  }
}

}  // namespace
}  // namespace boresight

#include "core/geometry/geodesy.h"

#include <cmath>

#include <GeographicLib/Geocentric.hpp>

namespace boresight {
namespace {

const GeographicLib::Geocentric& Wgs84() { return GeographicLib::Geocentric::WGS84(); }

}  // namespace

Eigen::Vector3d EcefFromGeodetic(const Geodetic& g) {
  Eigen::Vector3d x;
  Wgs84().Forward(RadToDeg(g.latitude_rad), RadToDeg(g.longitude_rad), g.height_m, x.x(), x.y(),
                  x.z());
  return x;
}

Geodetic GeodeticFromEcef(const Eigen::Vector3d& x) {
  double lat_deg, lon_deg, h;
  Wgs84().Reverse(x.x(), x.y(), x.z(), lat_deg, lon_deg, h);
  return Geodetic{DegToRad(lat_deg), DegToRad(lon_deg), h};
}

Eigen::Matrix3d EcefFromEnuRotation(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat);
  const double so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d r;
  // Columns: east, north, up expressed in ECEF.
  r << -so, -sl * co, cl * co,  //
      co, -sl * so, cl * so,    //
      0.0, cl, sl;
  return r;
}

Eigen::Matrix3d EnuFromNedRotation() {
  Eigen::Matrix3d r;
  r << 0, 1, 0,  //
      1, 0, 0,   //
      0, 0, -1;
  return r;
}

Eigen::Matrix3d EcefFromNedRotation(double lat, double lon) {
  return EcefFromEnuRotation(lat, lon) * EnuFromNedRotation();
}

LocalTangentFrame::LocalTangentFrame(const Geodetic& origin)
    : origin_(origin),
      local_from_ecef_rotation_(
          EcefFromEnuRotation(origin.latitude_rad, origin.longitude_rad).transpose()),
      origin_in_ecef_m_(EcefFromGeodetic(origin)) {}

LocalTangentFrame::~LocalTangentFrame() = default;
LocalTangentFrame::LocalTangentFrame(const LocalTangentFrame&) = default;
LocalTangentFrame& LocalTangentFrame::operator=(const LocalTangentFrame&) = default;

Eigen::Vector3d LocalTangentFrame::LocalFromEcef(const Eigen::Vector3d& x) const {
  return local_from_ecef_rotation_ * (x - origin_in_ecef_m_);
}

Eigen::Vector3d LocalTangentFrame::EcefFromLocal(const Eigen::Vector3d& x) const {
  return local_from_ecef_rotation_.transpose() * x + origin_in_ecef_m_;
}

Eigen::Vector3d LocalTangentFrame::LocalFromGeodetic(const Geodetic& g) const {
  return LocalFromEcef(EcefFromGeodetic(g));
}

Geodetic LocalTangentFrame::GeodeticFromLocal(const Eigen::Vector3d& x) const {
  return GeodeticFromEcef(EcefFromLocal(x));
}

Eigen::Matrix3d LocalTangentFrame::LocalFromNavRotation(double lat, double lon) const {
  return local_from_ecef_rotation_ * EcefFromNedRotation(lat, lon);
}

Rigid3d LocalTangentFrame::LocalFromBody(const Geodetic& position,
                                         const Eigen::Matrix3d& nav_from_body) const {
  return Rigid3d{LocalFromNavRotation(position.latitude_rad, position.longitude_rad) * nav_from_body,
                 LocalFromGeodetic(position)};
}

}  // namespace boresight

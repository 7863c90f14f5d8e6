#pragma once
// Geodesy on the WGS 84 ellipsoid, through GeographicLib.
//
//   geodetic : latitude, longitude (radians), ellipsoidal height (m)
//   ecef     : Earth-centred Earth-fixed, metres
//   local    : ENU tangent frame at a fixed origin (the flight's centre), metres
//   nav      : NED at a given position (see core/geometry/pose.h)
//
// LiDAR points are georeferenced in `local` with double precision: ECEF coordinates are
// ~6.4e6 m, where a float resolves only ~0.5 m.

#include <memory>

#include <Eigen/Core>

#include "core/geometry/pose.h"

namespace boresight {

struct Geodetic {
  double latitude_rad = 0.0;
  double longitude_rad = 0.0;
  double height_m = 0.0;  // above the WGS 84 ellipsoid
};

Eigen::Vector3d EcefFromGeodetic(const Geodetic& geodetic);
Geodetic GeodeticFromEcef(const Eigen::Vector3d& point_in_ecef_m);

// Rotation taking NED vectors at (lat, lon) to ECEF: R_ecef_from_ned.
Eigen::Matrix3d EcefFromNedRotation(double latitude_rad, double longitude_rad);
// Rotation taking ENU vectors at (lat, lon) to ECEF: R_ecef_from_enu.
Eigen::Matrix3d EcefFromEnuRotation(double latitude_rad, double longitude_rad);
// R_enu_from_ned (the same at every position): swaps x/y and flips z.
Eigen::Matrix3d EnuFromNedRotation();

// The flight's local ENU frame, fixed at `origin`.
class LocalTangentFrame {
 public:
  explicit LocalTangentFrame(const Geodetic& origin);
  ~LocalTangentFrame();
  LocalTangentFrame(const LocalTangentFrame& other);
  LocalTangentFrame& operator=(const LocalTangentFrame& other);

  const Geodetic& origin() const { return origin_; }

  Eigen::Vector3d LocalFromGeodetic(const Geodetic& geodetic) const;
  Geodetic GeodeticFromLocal(const Eigen::Vector3d& point_in_local_m) const;
  Eigen::Vector3d LocalFromEcef(const Eigen::Vector3d& point_in_ecef_m) const;
  Eigen::Vector3d EcefFromLocal(const Eigen::Vector3d& point_in_local_m) const;

  // R_local_from_nav for the NED frame at (lat, lon): includes the small rotation between
  // the NED frame there and the local frame at the origin (about 0.009 deg per km), which
  // matters at the accuracy boresight works at.
  Eigen::Matrix3d LocalFromNavRotation(double latitude_rad, double longitude_rad) const;

  // local_from_body for an INS solution (position + NED attitude).
  Rigid3d LocalFromBody(const Geodetic& position, const Eigen::Matrix3d& nav_from_body) const;

 private:
  Geodetic origin_;
  Eigen::Matrix3d local_from_ecef_rotation_;
  Eigen::Vector3d origin_in_ecef_m_;
};

}  // namespace boresight

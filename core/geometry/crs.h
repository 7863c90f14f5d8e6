#pragma once
// The coordinate reference systems of georeferenced point files (LAS), on WGS 84 through
// GeographicLib:
//   UTM zones      EPSG:32601..32660 (north), 32701..32760 (south): easting, northing, m;
//                  Z ellipsoidal height, m
//   geographic     EPSG:4326 (2D) and 4979 (3D): X longitude, Y latitude (degrees), Z
//                  ellipsoidal height, m (for 4326 too: LAS heights are then taken as such)
//   ECEF           EPSG:4978: Earth-centred Earth-fixed X, Y, Z, m
// Other datums (NAD83, ETRS89, ...) and vertical datums (geoid heights) are not converted and
// are refused by name, so that no metre-level datum shift passes silently into a calibration.

#include <Eigen/Core>
#include <string>

#include "core/geometry/geodesy.h"

namespace boresight {

class Crs {
 public:
  enum class Kind { kUtm, kGeographic, kEcef };

  // Throws Error naming the code and the supported ones for any other EPSG code.
  static Crs FromEpsg(int epsg);
  // "EPSG:32611" (case-insensitive prefix) -> 32611; false for other text.
  static bool ParseEpsgText(const std::string& text, int* epsg);
  // The WGS 84 UTM zone of a position (GeographicLib's standard zone).
  static Crs UtmFor(const Geodetic& position);
  // True when FromEpsg accepts the code.
  static bool IsSupportedEpsg(int epsg);

  Kind kind() const { return kind_; }
  int epsg() const { return epsg_; }
  int utm_zone() const { return zone_; }  // 1..60 for kUtm, else 0
  bool north() const { return north_; }
  // "WGS 84 / UTM zone 11N (EPSG:32611)"
  std::string Name() const;
  // OGC WKT (version 1, as LAS 1.4's WKT VLR holds), with the EPSG AUTHORITY.
  std::string Wkt() const;

  // File coordinates <-> geodetic / ECEF.
  Geodetic GeodeticFrom(const Eigen::Vector3d& coordinates) const;
  Eigen::Vector3d FromGeodetic(const Geodetic& geodetic) const;
  Eigen::Vector3d EcefFrom(const Eigen::Vector3d& coordinates) const;
  Eigen::Vector3d FromEcef(const Eigen::Vector3d& point_in_ecef_m) const;

 private:
  Kind kind_ = Kind::kEcef;
  int epsg_ = 4978;
  int zone_ = 0;
  bool north_ = true;
};

}  // namespace boresight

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
#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>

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

// A smooth map of 3D points (a CRS conversion) evaluated fast, for millions of points: per
// box cell of `cell` (input units per axis) a second-order Taylor model of the exact map about
// the cell's centre, from central differences (19 exact evaluations per cell, cached). For
// conversions between a local tangent frame and UTM / geographic coordinates near the Earth's
// surface the model is within 1e-6 m of the exact map in 256 m cells (measured in
// tests/core/geometry/crs_test.cc: 5e-7 m), 2000 times below a LAS file's 1 mm resolution, at
// about 1/50 of the exact conversion's cost. Not thread-safe (the cache); one per thread.
class CachedSmoothMap {
 public:
  using Map = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;
  // A zero cell size: no model, every point through the exact map (an affine map: ECEF).
  CachedSmoothMap(Map exact, const Eigen::Vector3d& cell);

  Eigen::Vector3d operator()(const Eigen::Vector3d& x);
  std::size_t cells() const { return cells_.size(); }

 private:
  struct Model {
    Eigen::Vector3d centre;
    Eigen::Vector3d value;
    Eigen::Matrix3d jacobian;
    Eigen::Matrix3d half_hessian[3];  // per output coordinate
  };
  const Model& ModelAt(std::int64_t key, const Eigen::Vector3d& centre);
  static Eigen::Vector3d Evaluate(const Model& m, const Eigen::Vector3d& offset);

  Map exact_;
  Eigen::Vector3d cell_;
  Eigen::Vector3d half_cell_;
  std::unordered_map<std::int64_t, Model> cells_;
  std::int64_t last_key_ = 0;
  const Model* last_ = nullptr;
};

// Local tangent frame -> file coordinates of `crs`, and back, through CachedSmoothMap (exact
// and affine for ECEF).
CachedSmoothMap CrsFromLocalMap(const LocalTangentFrame& frame, const Crs& crs);
CachedSmoothMap LocalFromCrsMap(const LocalTangentFrame& frame, const Crs& crs);

}  // namespace boresight

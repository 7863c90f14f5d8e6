#include "core/geometry/crs.h"

#include <GeographicLib/TransverseMercator.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/util/error.h"

namespace boresight {
namespace {

constexpr double kUtmFalseEasting = 500000.0;
constexpr double kUtmFalseNorthingSouth = 10000000.0;

double CentralMeridianDeg(int zone) { return 6.0 * zone - 183.0; }

const char* kWgs84Geogcs =
    "GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,298.257223563,"
    "AUTHORITY[\"EPSG\",\"7030\"]],AUTHORITY[\"EPSG\",\"6326\"]],PRIMEM[\"Greenwich\",0,"
    "AUTHORITY[\"EPSG\",\"8901\"]],UNIT[\"degree\",0.0174532925199433,AUTHORITY[\"EPSG\","
    "\"9122\"]]";

}  // namespace

bool Crs::IsSupportedEpsg(int epsg) {
  return epsg == 4326 || epsg == 4979 || epsg == 4978 || (epsg >= 32601 && epsg <= 32660) ||
         (epsg >= 32701 && epsg <= 32760);
}

Crs Crs::FromEpsg(int epsg) {
  if (!IsSupportedEpsg(epsg)) {
    throw Error("coordinate reference system EPSG:" + std::to_string(epsg) +
                " is not supported (supported: WGS 84 UTM zones EPSG:32601-32660 and "
                "32701-32760, geographic EPSG:4326 and 4979, ECEF EPSG:4978; other datums "
                "are not converted)");
  }
  Crs crs;
  crs.epsg_ = epsg;
  if (epsg == 4978) {
    crs.kind_ = Kind::kEcef;
  } else if (epsg == 4326 || epsg == 4979) {
    crs.kind_ = Kind::kGeographic;
  } else {
    crs.kind_ = Kind::kUtm;
    crs.north_ = epsg < 32700;
    crs.zone_ = epsg - (crs.north_ ? 32600 : 32700);
  }
  return crs;
}

bool Crs::ParseEpsgText(const std::string& text, int* epsg) {
  if (text.size() < 6) return false;
  std::string prefix = text.substr(0, 5);
  for (char& c : prefix) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (prefix != "EPSG:") return false;
  const std::string digits = text.substr(5);
  if (digits.empty() || digits.size() > 6) return false;
  for (char c : digits)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  *epsg = std::atoi(digits.c_str());
  return true;
}

Crs Crs::UtmFor(const Geodetic& position) {
  const int zone = GeographicLib::UTMUPS::StandardZone(RadToDeg(position.latitude_rad),
                                                       RadToDeg(position.longitude_rad),
                                                       GeographicLib::UTMUPS::UTM);
  return FromEpsg((position.latitude_rad >= 0 ? 32600 : 32700) + zone);
}

std::string Crs::Name() const {
  char text[96];
  switch (kind_) {
    case Kind::kUtm:
      std::snprintf(text, sizeof(text), "WGS 84 / UTM zone %d%c (EPSG:%d)", zone_,
                    north_ ? 'N' : 'S', epsg_);
      break;
    case Kind::kGeographic:
      std::snprintf(text, sizeof(text), "WGS 84 geographic (EPSG:%d)", epsg_);
      break;
    case Kind::kEcef:
      std::snprintf(text, sizeof(text), "WGS 84 ECEF (EPSG:%d)", epsg_);
      break;
  }
  return text;
}

std::string Crs::Wkt() const {
  const std::string authority = "AUTHORITY[\"EPSG\",\"" + std::to_string(epsg_) + "\"]";
  switch (kind_) {
    case Kind::kGeographic:
      return std::string(kWgs84Geogcs) + ",AXIS[\"Latitude\",NORTH],AXIS[\"Longitude\",EAST]," +
             authority + "]";
    case Kind::kEcef:
      return "GEOCCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,298.257223563,"
             "AUTHORITY[\"EPSG\",\"7030\"]],AUTHORITY[\"EPSG\",\"6326\"]],PRIMEM[\"Greenwich\","
             "0,AUTHORITY[\"EPSG\",\"8901\"]],UNIT[\"metre\",1,AUTHORITY[\"EPSG\",\"9001\"]],"
             "AXIS[\"Geocentric X\",OTHER],AXIS[\"Geocentric Y\",OTHER],AXIS[\"Geocentric Z\","
             "NORTH]," +
             authority + "]";
    case Kind::kUtm:
      break;
  }
  char head[64];
  std::snprintf(head, sizeof(head), "PROJCS[\"WGS 84 / UTM zone %d%c\",", zone_,
                north_ ? 'N' : 'S');
  char params[512];
  std::snprintf(params, sizeof(params),
                ",AUTHORITY[\"EPSG\",\"4326\"]],PROJECTION[\"Transverse_Mercator\"],"
                "PARAMETER[\"latitude_of_origin\",0],PARAMETER[\"central_meridian\",%d],"
                "PARAMETER[\"scale_factor\",0.9996],PARAMETER[\"false_easting\",500000],"
                "PARAMETER[\"false_northing\",%d],UNIT[\"metre\",1,AUTHORITY[\"EPSG\",\"9001\"]],"
                "AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH],",
                static_cast<int>(CentralMeridianDeg(zone_)), north_ ? 0 : 10000000);
  return std::string(head) + kWgs84Geogcs + params + authority + "]";
}

Geodetic Crs::GeodeticFrom(const Eigen::Vector3d& c) const {
  switch (kind_) {
    case Kind::kEcef:
      return GeodeticFromEcef(c);
    case Kind::kGeographic:
      return Geodetic{DegToRad(c.y()), DegToRad(c.x()), c.z()};
    case Kind::kUtm:
      break;
  }
  double lat_deg, lon_deg;
  GeographicLib::TransverseMercator::UTM().Reverse(
      CentralMeridianDeg(zone_), c.x() - kUtmFalseEasting,
      c.y() - (north_ ? 0.0 : kUtmFalseNorthingSouth), lat_deg, lon_deg);
  return Geodetic{DegToRad(lat_deg), DegToRad(lon_deg), c.z()};
}

Eigen::Vector3d Crs::FromGeodetic(const Geodetic& g) const {
  switch (kind_) {
    case Kind::kEcef:
      return EcefFromGeodetic(g);
    case Kind::kGeographic:
      return Eigen::Vector3d(RadToDeg(g.longitude_rad), RadToDeg(g.latitude_rad), g.height_m);
    case Kind::kUtm:
      break;
  }
  double x, y;
  GeographicLib::TransverseMercator::UTM().Forward(
      CentralMeridianDeg(zone_), RadToDeg(g.latitude_rad), RadToDeg(g.longitude_rad), x, y);
  return Eigen::Vector3d(x + kUtmFalseEasting, y + (north_ ? 0.0 : kUtmFalseNorthingSouth),
                         g.height_m);
}

Eigen::Vector3d Crs::EcefFrom(const Eigen::Vector3d& c) const {
  return kind_ == Kind::kEcef ? c : EcefFromGeodetic(GeodeticFrom(c));
}

Eigen::Vector3d Crs::FromEcef(const Eigen::Vector3d& x) const {
  return kind_ == Kind::kEcef ? x : FromGeodetic(GeodeticFromEcef(x));
}

CachedSmoothMap::CachedSmoothMap(Map exact, const Eigen::Vector3d& cell)
    : exact_(std::move(exact)), cell_(cell), half_cell_(0.5 * cell) {}

Eigen::Vector3d CachedSmoothMap::operator()(const Eigen::Vector3d& x) {
  if (!(cell_.minCoeff() > 0)) return exact_(x);
  if (last_ != nullptr) {  // the usual case: the previous point's cell
    const Eigen::Vector3d d = x - last_->centre;
    if (std::abs(d.x()) < half_cell_.x() && std::abs(d.y()) < half_cell_.y() &&
        std::abs(d.z()) < half_cell_.z()) {
      return Evaluate(*last_, d);
    }
  }
  const double ix = std::floor(x.x() / cell_.x()), iy = std::floor(x.y() / cell_.y()),
               iz = std::floor(x.z() / cell_.z());
  if (!(std::abs(ix) < 1e6 && std::abs(iy) < 1e6 && std::abs(iz) < 1e6)) return exact_(x);
  // 21 bits per axis.
  const std::int64_t key = ((static_cast<std::int64_t>(ix) + (1 << 20)) << 42) |
                           ((static_cast<std::int64_t>(iy) + (1 << 20)) << 21) |
                           (static_cast<std::int64_t>(iz) + (1 << 20));
  const Model& m =
      (last_ != nullptr && key == last_key_)
          ? *last_
          : ModelAt(key, Eigen::Vector3d(ix + 0.5, iy + 0.5, iz + 0.5).cwiseProduct(cell_));
  return Evaluate(m, x - m.centre);
}

Eigen::Vector3d CachedSmoothMap::Evaluate(const Model& m, const Eigen::Vector3d& d) {
  Eigen::Vector3d y = m.value + m.jacobian * d;
  for (int k = 0; k < 3; ++k) y[k] += d.dot(m.half_hessian[k] * d);
  return y;
}

const CachedSmoothMap::Model& CachedSmoothMap::ModelAt(std::int64_t key,
                                                       const Eigen::Vector3d& centre) {
  auto it = cells_.find(key);
  if (it == cells_.end()) {
    Model m;
    m.centre = centre;
    m.value = exact_(centre);
    const Eigen::Vector3d h = cell_ / 16.0;  // finite-difference steps per axis
    Eigen::Vector3d plus[3], minus[3];
    for (int j = 0; j < 3; ++j) {
      plus[j] = exact_(centre + h[j] * Eigen::Vector3d::Unit(j));
      minus[j] = exact_(centre - h[j] * Eigen::Vector3d::Unit(j));
      m.jacobian.col(j) = (plus[j] - minus[j]) / (2 * h[j]);
    }
    Eigen::Matrix3d hessian[3];
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d second = (plus[j] - 2 * m.value + minus[j]) / (h[j] * h[j]);
      for (int k = 0; k < 3; ++k) hessian[k](j, j) = second[k];
      for (int l = j + 1; l < 3; ++l) {
        const Eigen::Vector3d ej = h[j] * Eigen::Vector3d::Unit(j);
        const Eigen::Vector3d el = h[l] * Eigen::Vector3d::Unit(l);
        const Eigen::Vector3d mixed = (exact_(centre + ej + el) - exact_(centre + ej - el) -
                                       exact_(centre - ej + el) + exact_(centre - ej - el)) /
                                      (4 * h[j] * h[l]);
        for (int k = 0; k < 3; ++k) hessian[k](j, l) = hessian[k](l, j) = mixed[k];
      }
    }
    for (int k = 0; k < 3; ++k) m.half_hessian[k] = 0.5 * hessian[k];
    it = cells_.emplace(key, m).first;
  }
  last_key_ = key;
  last_ = &it->second;
  return it->second;
}

namespace {
constexpr double kCellM = 256.0;
constexpr double kCellDeg = 0.002;  // ~220 m of latitude
}  // namespace

CachedSmoothMap CrsFromLocalMap(const LocalTangentFrame& frame, const Crs& crs) {
  if (crs.kind() == Crs::Kind::kEcef) {
    return CachedSmoothMap(
        [frame](const Eigen::Vector3d& local) { return frame.EcefFromLocal(local); },
        Eigen::Vector3d::Zero());
  }
  return CachedSmoothMap(
      [frame, crs](const Eigen::Vector3d& local) {
        return crs.FromGeodetic(frame.GeodeticFromLocal(local));
      },
      Eigen::Vector3d::Constant(kCellM));
}

CachedSmoothMap LocalFromCrsMap(const LocalTangentFrame& frame, const Crs& crs) {
  if (crs.kind() == Crs::Kind::kEcef) {
    return CachedSmoothMap(
        [frame](const Eigen::Vector3d& ecef) { return frame.LocalFromEcef(ecef); },
        Eigen::Vector3d::Zero());
  }
  const Eigen::Vector3d cell = crs.kind() == Crs::Kind::kGeographic
                                   ? Eigen::Vector3d(kCellDeg, kCellDeg, kCellM)
                                   : Eigen::Vector3d::Constant(kCellM);
  return CachedSmoothMap(
      [frame, crs](const Eigen::Vector3d& coordinates) {
        return frame.LocalFromGeodetic(crs.GeodeticFrom(coordinates));
      },
      cell);
}

}  // namespace boresight

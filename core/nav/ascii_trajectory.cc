#include "core/nav/ascii_trajectory.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <utility>
#include <vector>

#include "core/geometry/crs.h"
#include "core/geometry/pose.h"
#include "core/util/error.h"

namespace boresight {
namespace {

enum Column {
  kTime,
  kLatitude,
  kLongitude,
  kHeight,
  kRoll,
  kPitch,
  kHeading,
  kVNorth,
  kVEast,
  kVUp,
  kColumnCount
};
constexpr int kRequiredColumns = kVNorth;  // kTime .. kHeading

const char* kColumnNames[kColumnCount] = {"GPSTime", "Latitude", "Longitude", "H-Ell", "Roll",
                                          "Pitch",   "Heading",  "VNorth",    "VEast", "VUp"};

int ColumnFromName(std::string name) {
  const std::size_t bracket = name.find_first_of("([{");
  if (bracket != std::string::npos && bracket > 0) name.resize(bracket);
  std::string key;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      key += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  static const std::map<std::string, int> names = {{"gpstime", kTime},
                                                   {"time", kTime},
                                                   {"sow", kTime},
                                                   {"gpsseconds", kTime},
                                                   {"latitude", kLatitude},
                                                   {"lat", kLatitude},
                                                   {"longitude", kLongitude},
                                                   {"lon", kLongitude},
                                                   {"long", kLongitude},
                                                   {"hell", kHeight},
                                                   {"height", kHeight},
                                                   {"ellheight", kHeight},
                                                   {"roll", kRoll},
                                                   {"pitch", kPitch},
                                                   {"heading", kHeading},
                                                   {"azimuth", kHeading},
                                                   {"yaw", kHeading},
                                                   {"vnorth", kVNorth},
                                                   {"velnorth", kVNorth},
                                                   {"veast", kVEast},
                                                   {"veleast", kVEast},
                                                   {"vup", kVUp},
                                                   {"velup", kVUp}};
  const auto it = names.find(key);
  return it == names.end() ? -1 : it->second;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> tokens;
  std::string current;
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == ',' || c == '\r' || c == ';') {
      if (!current.empty()) tokens.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) tokens.push_back(current);
  return tokens;
}

bool ParseNumber(const std::string& token, double* value) {
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(token.c_str(), &end);
  return end != token.c_str() && *end == '\0' && errno != ERANGE && std::isfinite(*value);
}

}  // namespace

std::vector<NavRecord> ReadNovatelAscii(const std::string& path) {
  std::ifstream file(path);
  if (!file) {
    throw Error(FileErrorMessage(
        path, std::string("cannot open ASCII trajectory: ") + std::strerror(errno)));
  }
  auto fail = [&path](int line, const std::string& problem) {
    throw Error(FileErrorMessage(path, "line " + std::to_string(line) + ": " + problem));
  };
  std::vector<int> index_of(kColumnCount, -1);
  bool have_header = false;
  std::vector<NavRecord> records;
  std::string text;
  int line = 0;
  while (std::getline(file, text)) {
    ++line;
    const std::vector<std::string> tokens = Split(text);
    if (tokens.empty() || tokens[0][0] == '#' || tokens[0][0] == '%') continue;
    double first;
    const bool numeric = ParseNumber(tokens[0], &first);
    if (!have_header) {
      if (numeric) {
        fail(line,
             "data before a header line naming the columns (expected e.g. \"GPSTime "
             "Latitude Longitude H-Ell Roll Pitch Heading\"; files of bare pose "
             "matrices carry no geodetic position and are not accepted)");
      }
      std::vector<int> found(kColumnCount, -1);
      for (std::size_t i = 0; i < tokens.size(); ++i) {
        const int column = ColumnFromName(tokens[i]);
        if (column >= 0 && found[column] < 0) found[column] = static_cast<int>(i);
      }
      int present = 0;
      for (int c = 0; c < kRequiredColumns; ++c) present += found[c] >= 0;
      if (present < 3) continue;  // a title line before the header
      for (int c = 0; c < kRequiredColumns; ++c) {
        if (found[c] < 0) fail(line, std::string("header has no '") + kColumnNames[c] + "' column");
      }
      index_of = found;
      have_header = true;
      continue;
    }
    if (!numeric) continue;  // unit line or repeated header
    NavRecord r;
    double values[kColumnCount] = {};
    for (int c = 0; c < kColumnCount; ++c) {
      if (index_of[c] < 0) continue;
      const auto i = static_cast<std::size_t>(index_of[c]);
      if (i >= tokens.size()) {
        fail(line, "only " + std::to_string(tokens.size()) + " values, no '" + kColumnNames[c] +
                       "' (column " + std::to_string(i + 1) + ")");
      }
      if (!ParseNumber(tokens[i], &values[c])) {
        fail(line, std::string("'") + kColumnNames[c] + "' value '" + tokens[i] +
                       "' is not a finite number");
      }
    }
    if (std::abs(values[kLatitude]) > 90.0 || std::abs(values[kLongitude]) > 360.0) {
      fail(line, "latitude/longitude outside the range of degrees");
    }
    r.time_gps_sow = values[kTime];
    if (!records.empty() && !(r.time_gps_sow > records.back().time_gps_sow)) {
      char message[160];
      std::snprintf(message, sizeof(message),
                    "time %.6f s does not follow the previous record's %.6f s (times must "
                    "strictly increase)",
                    r.time_gps_sow, records.back().time_gps_sow);
      fail(line, message);
    }
    r.position =
        Geodetic{DegToRad(values[kLatitude]), DegToRad(values[kLongitude]), values[kHeight]};
    r.roll_rad = DegToRad(values[kRoll]);
    r.pitch_rad = DegToRad(values[kPitch]);
    r.heading_rad = WrapAngleRad(DegToRad(values[kHeading]));
    r.velocity_ned_mps = Eigen::Vector3d(values[kVNorth], values[kVEast], -values[kVUp]);
    records.push_back(r);
  }
  if (!have_header) {
    throw Error(FileErrorMessage(path,
                                 "no header line naming the columns (GPSTime Latitude "
                                 "Longitude H-Ell Roll Pitch Heading)"));
  }
  if (records.empty()) throw Error(FileErrorMessage(path, "no trajectory records"));
  return records;
}

bool AsciiColumnMap::TimeTypeFromString(const std::string& name, TimeType* type) {
  for (TimeType t : {TimeType::kGpsSecondsOfWeek, TimeType::kGpsWeekSeconds,
                     TimeType::kUtcSecondsOfWeek, TimeType::kUnix}) {
    if (name == ToString(t)) {
      *type = t;
      return true;
    }
  }
  return false;
}

const char* AsciiColumnMap::ToString(TimeType type) {
  switch (type) {
    case TimeType::kGpsSecondsOfWeek:
      return "gps-sow";
    case TimeType::kGpsWeekSeconds:
      return "gps-week-sow";
    case TimeType::kUtcSecondsOfWeek:
      return "utc-sow";
    case TimeType::kUnix:
      return "unix";
  }
  return "?";
}

std::string AsciiColumnMap::Problem() const {
  for (const auto& [column, name] :
       std::vector<std::pair<int, const char*>>{{time, "time"},
                                                {week, "week"},
                                                {latitude, "latitude"},
                                                {longitude, "longitude"},
                                                {easting, "easting"},
                                                {northing, "northing"},
                                                {height, "height"},
                                                {roll, "roll"},
                                                {pitch, "pitch"},
                                                {heading, "heading"}}) {
    if (column < 0 || column > 1000) {
      return std::string("column ") + name + " = " + std::to_string(column) +
             " (columns are numbered from 1)";
    }
  }
  if (time == 0) return "no time column";
  if (time_type == TimeType::kGpsWeekSeconds && week == 0) {
    return "time type gps-week-sow needs a week column";
  }
  const bool geodetic = latitude > 0 || longitude > 0;
  const bool projected = easting > 0 || northing > 0;
  if (geodetic == projected) return "give latitude and longitude, or easting and northing";
  if (geodetic && (latitude == 0 || longitude == 0)) return "latitude needs longitude";
  if (projected && (easting == 0 || northing == 0)) return "easting needs northing";
  if (projected && !(Crs::IsSupportedEpsg(epsg) && Crs::FromEpsg(epsg).kind() == Crs::Kind::kUtm)) {
    return "easting and northing need a UTM CRS (crs: EPSG:326zz or 327zz)";
  }
  if (height == 0) return "no height column";
  if (roll == 0 || pitch == 0 || heading == 0) return "roll, pitch and heading columns are needed";
  if (skip_lines < 0) return "skip_lines must be >= 0";
  if (leap_seconds < 0 || leap_seconds > 100) return "leap seconds outside 0..100";
  return "";
}

std::vector<NavRecord> ReadAsciiTrajectory(const std::string& path, const AsciiColumnMap& map) {
  const std::string problem = map.Problem();
  if (!problem.empty()) throw Error(FileErrorMessage(path, "column map: " + problem));
  std::ifstream file(path);
  if (!file) {
    throw Error(FileErrorMessage(
        path, std::string("cannot open ASCII trajectory: ") + std::strerror(errno)));
  }
  auto fail = [&path](int line, const std::string& what) {
    throw Error(FileErrorMessage(path, "line " + std::to_string(line) + ": " + what));
  };
  constexpr double kSecondsPerWeek = 604800.0;
  constexpr double kGpsEpochUnixS = 315964800.0;  // 1980-01-06 00:00:00 UTC
  const Crs crs = map.easting > 0 ? Crs::FromEpsg(map.epsg) : Crs::FromEpsg(4979);
  const double angle = map.radians ? 1.0 : DegToRad(1.0);
  std::vector<NavRecord> records;
  double first_week = -1.0;
  std::string text;
  int line = 0;
  while (std::getline(file, text)) {
    ++line;
    if (line <= map.skip_lines) continue;
    const std::vector<std::string> tokens = Split(text);
    if (tokens.empty() || tokens[0][0] == '#' || tokens[0][0] == '%') continue;
    auto value = [&](int column, const char* name) {
      if (column == 0) return 0.0;
      const auto i = static_cast<std::size_t>(column - 1);
      if (i >= tokens.size()) {
        fail(line, "only " + std::to_string(tokens.size()) + " values, no " + name + " (column " +
                       std::to_string(column) + ")");
      }
      double v = 0.0;
      if (!ParseNumber(tokens[i], &v)) {
        fail(line, std::string(name) + " (column " + std::to_string(column) + ") '" + tokens[i] +
                       "' is not a finite number");
      }
      return v;
    };
    double t = value(map.time, "time");
    switch (map.time_type) {
      case AsciiColumnMap::TimeType::kGpsSecondsOfWeek:
        break;
      case AsciiColumnMap::TimeType::kGpsWeekSeconds: {
        const double week = value(map.week, "week");
        if (first_week < 0) first_week = week;
        t += (week - first_week) * kSecondsPerWeek;  // a flight across the week boundary
        break;
      }
      case AsciiColumnMap::TimeType::kUtcSecondsOfWeek:
        t += map.leap_seconds;
        break;
      case AsciiColumnMap::TimeType::kUnix:
        t = std::fmod(t - kGpsEpochUnixS + map.leap_seconds, kSecondsPerWeek);
        break;
    }
    NavRecord r;
    r.time_gps_sow = t;
    if (!records.empty() && !(t > records.back().time_gps_sow)) {
      char message[160];
      std::snprintf(message, sizeof(message),
                    "time %.6f s does not follow the previous record's %.6f s (times must "
                    "strictly increase)",
                    t, records.back().time_gps_sow);
      fail(line, message);
    }
    const double h = value(map.height, "height");
    if (map.easting > 0) {
      r.position = crs.GeodeticFrom(
          Eigen::Vector3d(value(map.easting, "easting"), value(map.northing, "northing"), h));
    } else {
      r.position = Geodetic{value(map.latitude, "latitude") * angle,
                            value(map.longitude, "longitude") * angle, h};
    }
    if (!(std::abs(r.position.latitude_rad) <= kPi / 2) ||
        !(std::abs(r.position.longitude_rad) <= 2 * kPi)) {
      fail(line, "latitude / longitude out of range (degrees or radians as the map says?)");
    }
    r.roll_rad = value(map.roll, "roll") * angle;
    r.pitch_rad = value(map.pitch, "pitch") * angle;
    r.heading_rad = WrapAngleRad(value(map.heading, "heading") * angle);
    records.push_back(r);
  }
  if (records.empty()) throw Error(FileErrorMessage(path, "no trajectory records"));
  return records;
}

}  // namespace boresight

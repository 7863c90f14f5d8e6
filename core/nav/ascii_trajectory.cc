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
// A line naming at least this many of the required columns is the header (and must name them
// all); fewer is a title line of the export's header block.
constexpr int kHeaderMinNames = 5;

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
  static const std::map<std::string, int> names = {
      {"gpstime", kTime},     {"time", kTime},
      {"sow", kTime},         {"gpsseconds", kTime},
      {"utctime", kTime},     {"latitude", kLatitude},
      {"lat", kLatitude},     {"longitude", kLongitude},
      {"lon", kLongitude},    {"long", kLongitude},
      {"hell", kHeight},      {"height", kHeight},
      {"ellheight", kHeight}, {"roll", kRoll},
      {"pitch", kPitch},      {"heading", kHeading},
      {"azimuth", kHeading},  {"yaw", kHeading},
      {"vnorth", kVNorth},    {"velnorth", kVNorth},
      {"veast", kVEast},      {"veleast", kVEast},
      {"vup", kVUp},          {"velup", kVUp}};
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

// Column names of a header line separated by commas or tabs, trimmed, upper-case, inner
// blanks collapsed ("ELLIPSOID HEIGHT").
std::vector<std::string> SplitNames(const std::string& line) {
  std::vector<std::string> names(1);
  for (char c : line) {
    if (c == ',' || c == '\t') {
      names.emplace_back();
    } else if (c == ' ' || c == '\r') {
      if (!names.back().empty() && names.back().back() != ' ') names.back() += ' ';
    } else {
      names.back() += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    }
  }
  for (std::string& n : names) {
    while (!n.empty() && n.back() == ' ') n.pop_back();
  }
  return names;
}

bool ParseNumber(const std::string& token, double* value) {
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(token.c_str(), &end);
  return end != token.c_str() && *end == '\0' && errno != ERANGE && std::isfinite(*value);
}

}  // namespace

std::vector<NavRecord> ReadNovatelAscii(const std::string& path, std::string* time_column) {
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
      // A title line before the header ("Master 1: ... Lat ... Lon ... Height ...").
      if (present < kHeaderMinNames) continue;
      for (int c = 0; c < kRequiredColumns; ++c) {
        if (found[c] < 0) fail(line, std::string("header has no '") + kColumnNames[c] + "' column");
      }
      index_of = found;
      have_header = true;
      if (time_column != nullptr) *time_column = tokens[static_cast<std::size_t>(found[kTime])];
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

bool AsciiColumnMap::FromPreset(const std::string& name, AsciiColumnMap* map) {
  if (name == "pospac-export") {
    AsciiColumnMap m;
    m.time = 1;
    m.latitude = 6;
    m.longitude = 7;
    m.height = 8;
    m.roll = 9;
    m.pitch = 10;
    m.heading = 11;
    m.east_velocity = 12;
    m.north_velocity = 13;
    m.up_velocity = 14;
    m.skip_header_lines = true;
    m.expected_names = {{1, "TIME"},           {6, "LATITUDE"},        {7, "LONGITUDE"},
                        {9, "ROLL"},           {10, "PITCH"},          {11, "HEADING"},
                        {12, "EAST VELOCITY"}, {13, "NORTH VELOCITY"}, {14, "UP VELOCITY"}};
    m.leap_seconds = map->leap_seconds;
    m.preset = name;
    *map = m;
    return true;
  }
  if (name == "inertial-explorer") {
    AsciiColumnMap m;
    m.columns_by_header_names = true;
    m.leap_seconds = map->leap_seconds;
    m.preset = name;
    *map = m;
    return true;
  }
  return false;
}

const std::vector<std::string>& AsciiColumnMap::PresetNames() {
  static const std::vector<std::string> names = {"pospac-export", "inertial-explorer"};
  return names;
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
  if (leap_seconds < 0 || leap_seconds > 100) return "leap seconds outside 0..100";
  if (columns_by_header_names) {
    if (time_type == TimeType::kGpsWeekSeconds) {
      return "time type gps-week-sow needs a week column by number; the " + preset +
             " preset finds its columns by the header's names (use gps-sow, utc-sow or unix)";
    }
    if (radians) return "the " + preset + " preset reads angles in degrees";
    return "";
  }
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
                                                {heading, "heading"},
                                                {north_velocity, "north_velocity"},
                                                {east_velocity, "east_velocity"},
                                                {up_velocity, "up_velocity"}}) {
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
  const int velocities = (north_velocity > 0) + (east_velocity > 0) + (up_velocity > 0);
  if (velocities != 0 && velocities != 3) {
    return "give all three velocity columns (north_velocity, east_velocity, up_velocity) or none";
  }
  if (skip_lines < 0) return "skip_lines must be >= 0";
  return "";
}

namespace {

constexpr double kSecondsPerWeek = 604800.0;
constexpr double kGpsEpochUnixS = 315964800.0;  // 1980-01-06 00:00:00 UTC

// A time of `map.time_type` (without the week column) as GPS seconds of week.
double GpsSecondsOfWeek(double t, const AsciiColumnMap& map) {
  switch (map.time_type) {
    case AsciiColumnMap::TimeType::kUtcSecondsOfWeek:
      return t + map.leap_seconds;
    case AsciiColumnMap::TimeType::kUnix:
      return std::fmod(t - kGpsEpochUnixS + map.leap_seconds, kSecondsPerWeek);
    case AsciiColumnMap::TimeType::kGpsSecondsOfWeek:
    case AsciiColumnMap::TimeType::kGpsWeekSeconds:
      break;
  }
  return t;
}

}  // namespace

std::vector<NavRecord> ReadAsciiTrajectory(const std::string& path, const AsciiColumnMap& map) {
  const std::string problem = map.Problem();
  if (!problem.empty()) throw Error(FileErrorMessage(path, "column map: " + problem));
  if (map.columns_by_header_names) {
    std::string time_column;
    std::vector<NavRecord> records = ReadNovatelAscii(path, &time_column);
    AsciiColumnMap by_name = map;
    // The header says when the times are UTC ("UTCTime"): read them so.
    if (by_name.time_type == AsciiColumnMap::TimeType::kGpsSecondsOfWeek &&
        (time_column.rfind("UTC", 0) == 0 || time_column.rfind("utc", 0) == 0)) {
      by_name.time_type = AsciiColumnMap::TimeType::kUtcSecondsOfWeek;
    }
    for (NavRecord& r : records) r.time_gps_sow = GpsSecondsOfWeek(r.time_gps_sow, by_name);
    for (std::size_t i = 1; i < records.size(); ++i) {
      if (!(records[i].time_gps_sow > records[i - 1].time_gps_sow)) {
        throw Error(FileErrorMessage(path,
                                     "times do not strictly increase once converted to "
                                     "GPS seconds of week (a week boundary in unix or "
                                     "UTC times?)"));
      }
    }
    return records;
  }
  std::ifstream file(path);
  if (!file) {
    throw Error(FileErrorMessage(
        path, std::string("cannot open ASCII trajectory: ") + std::strerror(errno)));
  }
  auto fail = [&path](int line, const std::string& what) {
    throw Error(FileErrorMessage(path, "line " + std::to_string(line) + ": " + what));
  };
  const Crs crs = map.easting > 0 ? Crs::FromEpsg(map.epsg) : Crs::FromEpsg(4979);
  const double angle = map.radians ? 1.0 : DegToRad(1.0);
  std::vector<NavRecord> records;
  const std::vector<int> mapped = {
      map.time,           map.week,          map.latitude,   map.longitude, map.easting,
      map.northing,       map.height,        map.roll,       map.pitch,     map.heading,
      map.north_velocity, map.east_velocity, map.up_velocity};
  double first_week = -1.0;
  bool names_checked = map.expected_names.empty();
  std::string text;
  int line = 0;
  while (std::getline(file, text)) {
    ++line;
    if (line <= map.skip_lines) continue;
    const std::vector<std::string> tokens = Split(text);
    if (tokens.empty() || tokens[0][0] == '#' || tokens[0][0] == '%') continue;
    if (records.empty() && (map.skip_header_lines || !names_checked)) {
      bool record = true;
      for (int column : mapped) {
        double v = 0.0;
        if (column > 0 && (static_cast<std::size_t>(column) > tokens.size() ||
                           !ParseNumber(tokens[static_cast<std::size_t>(column - 1)], &v))) {
          record = false;
        }
      }
      if (!record && !names_checked) {
        const std::vector<std::string> names = SplitNames(text);
        int known = 0;
        for (const auto& [column, name] : map.expected_names) {
          known += std::find(names.begin(), names.end(), name) != names.end();
        }
        if (known >= 3) {  // the column-name line
          for (const auto& [column, name] : map.expected_names) {
            const auto i = static_cast<std::size_t>(column - 1);
            const std::string found = i < names.size() ? names[i] : "nothing";
            if (found != name) {
              fail(line, "not the " + map.preset + " layout: column " + std::to_string(column) +
                             " is '" + found + "', expected '" + name +
                             "' (give trajectory.columns for this file's layout)");
            }
          }
          names_checked = true;
          continue;
        }
      }
      if (!record && map.skip_header_lines) continue;
    }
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
    double t = GpsSecondsOfWeek(value(map.time, "time"), map);
    if (map.time_type == AsciiColumnMap::TimeType::kGpsWeekSeconds) {
      const double week = value(map.week, "week");
      if (first_week < 0) first_week = week;
      t += (week - first_week) * kSecondsPerWeek;  // a flight across the week boundary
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
    if (map.north_velocity > 0) {
      r.velocity_ned_mps = Eigen::Vector3d(value(map.north_velocity, "north_velocity"),
                                           value(map.east_velocity, "east_velocity"),
                                           -value(map.up_velocity, "up_velocity"));
    }
    records.push_back(r);
  }
  if (records.empty()) throw Error(FileErrorMessage(path, "no trajectory records"));
  return records;
}

}  // namespace boresight

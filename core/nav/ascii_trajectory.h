#pragma once
// ASCII trajectory exports in the style of NovAtel Inertial Explorer / POSPac ("novatel-ascii"
// in the flight manifest): a header line naming the columns, then one record per line.
//
//   # comments (also %), blank lines and unit lines such as "(sec) (deg) (deg) (m)" are skipped
//   GPSTime  Latitude  Longitude  H-Ell  Roll  Pitch  Heading  VNorth  VEast  VUp
//   400825.000  37.76475432  -119.02382360  6991.647  -0.090  2.906  165.009  -103.3 38.8 0.0
//
// Columns are separated by blanks, tabs or commas and matched by name, case-insensitively,
// ignoring a unit suffix in brackets ("Latitude(deg)", "H-Ell[m]"):
//   time      GPSTime | Time | SOW | GPSSeconds      GPS seconds of week, s   (required)
//             | UTCTime                              (UTC seconds of week: see below)
//   latitude  Latitude | Lat                         degrees                  (required)
//   longitude Longitude | Lon | Long                 degrees                  (required)
//   height    H-Ell | HEll | Height | EllHeight      ellipsoidal, m           (required)
//   roll, pitch                                      degrees                  (required)
//   heading   Heading | Azimuth | Yaw                true heading, degrees    (required)
//   VNorth | VEast | VUp  (or VelNorth ...)          m/s                      (optional)
// Angles follow core/geometry/pose.h (R_nav_from_body = Rz(heading) Ry(pitch) Rx(roll)).
// Lines before the header that name fewer than five of the required columns are the export's
// title block and skipped ("Master 1: Name BASE, Lat ..., Lon ..., Height ..."); a line naming
// five or six is a header with a column missing, an error. Files without such a header (e.g.
// bare 3x4 pose matrices relative to the first pose) are rejected: they carry no geodetic
// position.
//
// Errors name the file, the line and the problem (missing column, non-numeric value, too few
// values, times that do not strictly increase, no records).

#include <string>
#include <utility>
#include <vector>

#include "core/nav/nav_record.h"

namespace boresight {

// `time_column`, when given, receives the time column's name as the header writes it.
// A "UTCTime" column is read as is (seconds of week); ReadAsciiTrajectory's inertial-explorer
// preset adds the leap seconds.
std::vector<NavRecord> ReadNovatelAscii(const std::string& path,
                                        std::string* time_column = nullptr);

// Any ASCII trajectory export, by a column map ("ascii" in the flight manifest, with
// trajectory.columns etc.): values separated by blanks, tabs, commas or semicolons; the first
// `skip_lines` lines and lines starting with # or % skipped. Columns are numbered from 1.
struct AsciiColumnMap {
  enum class TimeType {
    kGpsSecondsOfWeek,  // "gps-sow": GPS seconds of week
    kGpsWeekSeconds,    // "gps-week-sow": a GPS week column and GPS seconds of week
    kUtcSecondsOfWeek,  // "utc-sow": UTC seconds of week (GPS = UTC + leap seconds)
    kUnix,              // "unix": seconds since 1970-01-01 UTC
  };
  int time = 0;  // required
  int week = 0;  // required for kGpsWeekSeconds
  // Position: latitude + longitude (degrees or radians) or easting + northing in `epsg`
  // (core/geometry/crs.h; UTM); height ellipsoidal, m.
  int latitude = 0, longitude = 0, easting = 0, northing = 0, height = 0;
  int roll = 0, pitch = 0, heading = 0;  // required; heading is the true heading
  int north_velocity = 0, east_velocity = 0, up_velocity = 0;  // optional, m/s (all or none)
  TimeType time_type = TimeType::kGpsSecondsOfWeek;
  bool radians = false;  // angles (and latitude / longitude) in radians rather than degrees
  int skip_lines = 0;
  // "skip_lines: auto": every line before the first record is header (a record: every mapped
  // column a number). After the first record, a line that is not a record is an error.
  bool skip_header_lines = false;
  // A preset's column names (column number, name as the exporter writes it). When the file
  // has a column-name line before its first record (the first line holding at least three of
  // these names, separated by commas or tabs), each name must stand at its column; a file
  // laid out otherwise is refused naming the column. Empty: nothing checked.
  std::vector<std::pair<int, std::string>> expected_names;
  // Columns found by the names in the file's header line (ReadNovatelAscii) instead of by
  // number: the Inertial Explorer preset, whose export profiles choose their own columns.
  bool columns_by_header_names = false;
  std::string preset;     // the preset this map came from ("" when none), for messages
  int epsg = 0;           // CRS of easting / northing
  int leap_seconds = 18;  // GPS - UTC, s (utc-sow, unix)

  // Named layouts of the common post-processing exports (trajectory.preset in the manifest):
  //   "pospac-export"      Applanix POSPac MMS "POS Export Utility" text: a header block,
  //                        then TIME, DISTANCE, EASTING, NORTHING, ELLIPSOID HEIGHT, LATITUDE,
  //                        LONGITUDE, ELLIPSOID HEIGHT, ROLL, PITCH, HEADING, EAST VELOCITY,
  //                        NORTH VELOCITY, UP VELOCITY, ... (GPS seconds of week, degrees);
  //   "inertial-explorer"  NovAtel Inertial Explorer export wizard text: a header block, a
  //                        line naming the profile's columns (GPSTime, Latitude, Longitude,
  //                        H-Ell, Roll, Pitch, Heading, optional VNorth/VEast/VUp), a unit
  //                        line, then records; columns found by name (ReadNovatelAscii).
  // Returns false for an unknown name. Keys given beside the preset override it.
  static bool FromPreset(const std::string& name, AsciiColumnMap* map);
  static const std::vector<std::string>& PresetNames();

  static bool TimeTypeFromString(const std::string& name, TimeType* type);
  static const char* ToString(TimeType type);
  // Empty when usable, else what is wrong (a required column missing, both or neither of
  // latitude/longitude and easting/northing, no CRS for easting/northing, ...).
  std::string Problem() const;
};

// Throws Error naming the file, the line and the problem (too few values, a value that is no
// number, times that do not strictly increase, no records, a bad map).
std::vector<NavRecord> ReadAsciiTrajectory(const std::string& path, const AsciiColumnMap& map);

}  // namespace boresight

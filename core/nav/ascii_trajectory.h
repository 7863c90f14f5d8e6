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
//   latitude  Latitude | Lat                         degrees                  (required)
//   longitude Longitude | Lon | Long                 degrees                  (required)
//   height    H-Ell | HEll | Height | EllHeight      ellipsoidal, m           (required)
//   roll, pitch                                      degrees                  (required)
//   heading   Heading | Azimuth | Yaw                true heading, degrees    (required)
//   VNorth | VEast | VUp  (or VelNorth ...)          m/s                      (optional)
// Angles follow core/geometry/pose.h (R_nav_from_body = Rz(heading) Ry(pitch) Rx(roll)).
// Files without such a header (e.g. bare 3x4 pose matrices relative to the first pose) are
// rejected: they carry no geodetic position.
//
// Errors name the file, the line and the problem (missing column, non-numeric value, too few
// values, times that do not strictly increase, no records).

#include <string>
#include <vector>

#include "core/nav/nav_record.h"

namespace boresight {

std::vector<NavRecord> ReadNovatelAscii(const std::string& path);

}  // namespace boresight

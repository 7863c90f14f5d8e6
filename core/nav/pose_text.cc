#include "core/nav/pose_text.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

[[noreturn]] void FailLine(const std::string& path, int line, const std::string& problem) {
  throw Error(FileErrorMessage(path, "line " + std::to_string(line) + ": " + problem));
}

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's algorithm).
std::int64_t DaysSince1970(int year, int month, int day) {
  year -= month <= 2 ? 1 : 0;
  const std::int64_t era = (year >= 0 ? year : year - 399) / 400;
  const std::int64_t yoe = year - era * 400;
  const std::int64_t doy = (153 * (month + (month > 2 ? -3 : 9)) + 2) / 5 + day - 1;
  const std::int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

bool ParseNumber(const std::string& text, double* value) {
  if (text.empty() || text.size() > 64) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(*value);
}

// "YYYY-MM-DD-HH-MM-SS-mmm" (also with '_', ':', '.' or 'T' separators): the clock time as
// whole seconds since 1970 (no leap seconds) and the fraction. False for other text.
bool ParseClockTime(const std::string& text, std::int64_t* whole_s, double* fraction_s) {
  int parts[7] = {0, 0, 0, 0, 0, 0, 0};
  int n = 0, digits = 0, fraction_digits = 0;
  bool in_number = false;
  for (char c : text) {
    if (c >= '0' && c <= '9') {
      if (!in_number) {
        if (n == 7) return false;
        in_number = true;
        digits = 0;
        ++n;
      }
      if (++digits > 9) return false;
      parts[n - 1] = parts[n - 1] * 10 + (c - '0');
      if (n == 7) fraction_digits = digits;
    } else if (c == '-' || c == '_' || c == ':' || c == '.' || c == 'T') {
      if (!in_number) return false;
      in_number = false;
    } else {
      return false;
    }
  }
  if (n < 6 || !in_number) return false;
  const int year = parts[0], month = parts[1], day = parts[2];
  if (year < 1980 || year > 2200 || month < 1 || month > 12 || day < 1 || day > 31 ||
      parts[3] > 23 || parts[4] > 59 || parts[5] > 60) {
    return false;
  }
  *whole_s = DaysSince1970(year, month, day) * 86400 + parts[3] * 3600 + parts[4] * 60 + parts[5];
  *fraction_s = n == 7 ? parts[6] / std::pow(10.0, fraction_digits) : 0.0;
  return true;
}

std::vector<std::string> Values(const std::string& line) {
  std::vector<std::string> values;
  std::string current;
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
      if (!current.empty()) values.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) values.push_back(current);
  return values;
}

}  // namespace

std::vector<NavRecord> ReadPoseText(const std::string& path, const PoseTextOptions& options,
                                    const LocalTangentFrame& frame) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(FileErrorMessage(path, "cannot open the pose file"));
  const std::size_t expected = options.three_by_four ? 13 : 8;
  const char* layout = options.three_by_four ? "stamp r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz"
                                             : "time x y z qx qy qz qw";
  std::vector<NavRecord> records;
  std::string line;
  int line_number = 0;
  double last_time = -std::numeric_limits<double>::infinity();
  while (std::getline(in, line)) {
    ++line_number;
    if (line.size() > 4096) FailLine(path, line_number, "line longer than 4096 characters");
    const std::vector<std::string> values = Values(line);
    if (values.empty() || values[0][0] == '#' || values[0][0] == '%') continue;
    if (values.size() != expected) {
      FailLine(path, line_number,
               std::to_string(values.size()) + " values, expected " + std::to_string(expected) +
                   " (" + layout + ")");
    }
    // Time.
    double time_gps_sow = 0.0;
    double seconds = 0.0;
    std::int64_t whole_s = 0;
    double fraction_s = 0.0;
    if (ParseNumber(values[0], &seconds)) {
      if (options.time_system == TimeSystem::kUnix && !(seconds > 1.0e8)) {
        FailLine(path, line_number,
                 "time " + values[0] +
                     " is not a Unix time (before 1973); if the file holds GPS seconds of week "
                     "set trajectory.time_system: gps-sow");
      }
      if (options.time_system == TimeSystem::kGpsSow && !(seconds > -1.0 && seconds < 608400.0)) {
        FailLine(path, line_number,
                 "time " + values[0] +
                     " is not a GPS second of week; if the file holds Unix times set "
                     "trajectory.time_system: unix");
      }
      time_gps_sow = GpsSecondsOfWeek(seconds, options.time_system, options.leap_seconds);
    } else if (ParseClockTime(values[0], &whole_s, &fraction_s)) {
      const double offset_s = options.utc_offset_h * 3600.0;
      const double unix_whole = static_cast<double>(whole_s) - std::round(offset_s);
      time_gps_sow = GpsSecondsOfWeek(unix_whole, TimeSystem::kUnix, options.leap_seconds) +
                     fraction_s - (offset_s - std::round(offset_s));
    } else {
      FailLine(path, line_number,
               "'" + values[0].substr(0, 40) +
                   "' is neither a time in seconds nor a clock time YYYY-MM-DD-HH-MM-SS-mmm");
    }
    if (!(time_gps_sow > last_time)) {
      FailLine(path, line_number,
               "times must strictly increase (" + values[0] + " after the previous line's)");
    }
    last_time = time_gps_sow;
    double v[12];
    for (std::size_t k = 1; k < expected; ++k) {
      if (!ParseNumber(values[k], &v[k - 1])) {
        FailLine(path, line_number,
                 "value " + std::to_string(k + 1) + " '" + values[k].substr(0, 40) +
                     "' is not a finite number");
      }
    }
    Eigen::Matrix3d local_from_body;
    Eigen::Vector3d position_local_m;
    if (options.three_by_four) {
      local_from_body << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
      position_local_m << v[3], v[7], v[11];
      const double error =
          (local_from_body.transpose() * local_from_body - Eigen::Matrix3d::Identity())
              .cwiseAbs()
              .maxCoeff();
      if (error > 1e-4 || local_from_body.determinant() < 0.0) {
        FailLine(path, line_number,
                 "the 3x3 part is not a rotation (R^T R differs from I by " +
                     std::to_string(error) + " or det < 0)");
      }
      // Re-orthonormalise the printed digits (9 decimals) so the trajectory's rotation is exact.
      local_from_body = Eigen::Quaterniond(local_from_body).normalized().toRotationMatrix();
    } else {
      position_local_m << v[0], v[1], v[2];
      const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);  // w, x, y, z
      if (std::fabs(q.norm() - 1.0) > 1e-3) {
        FailLine(path, line_number,
                 "quaternion (qx qy qz qw) has length " + std::to_string(q.norm()) + ", not 1");
      }
      local_from_body = q.normalized().toRotationMatrix();
    }
    records.push_back(
        NavRecordFromLocalPose(time_gps_sow, Rigid3d{local_from_body, position_local_m}, frame));
  }
  if (records.empty())
    throw Error(FileErrorMessage(path, std::string("no poses (") + layout + ")"));
  DeriveMotionFromPoses(&records, frame);
  return records;
}

NavRecord NavRecordFromLocalPose(double time_gps_sow, const Rigid3d& local_from_body,
                                 const LocalTangentFrame& frame) {
  NavRecord r;
  r.time_gps_sow = time_gps_sow;
  r.position = frame.GeodeticFromLocal(local_from_body.translation);
  const Eigen::Matrix3d nav_from_body =
      frame.LocalFromNavRotation(r.position.latitude_rad, r.position.longitude_rad).transpose() *
      local_from_body.rotation;
  const Eigen::Vector3d rpy = RollPitchYawFromRotation(nav_from_body);
  r.roll_rad = rpy[0];
  r.pitch_rad = rpy[1];
  r.heading_rad = rpy[2];
  return r;
}

void DeriveMotionFromPoses(std::vector<NavRecord>* records, const LocalTangentFrame& frame) {
  const std::size_t n = records->size();
  if (n < 2) return;
  std::vector<Rigid3d> poses(n);
  for (std::size_t i = 0; i < n; ++i) {
    const NavRecord& r = (*records)[i];
    poses[i] = frame.LocalFromBody(r.position,
                                   NavFromBodyRotation(r.roll_rad, r.pitch_rad, r.heading_rad));
  }
  // Differences over +-0.25 s: at 200 Hz, neighbouring records' centimetre noise would make
  // metres per second of velocity noise.
  constexpr double kHalfWindowS = 0.25;
  std::size_t a = 0, b = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = (*records)[i].time_gps_sow;
    while ((*records)[a].time_gps_sow < t - kHalfWindowS) ++a;
    while (b + 1 < n && (*records)[b + 1].time_gps_sow <= t + kHalfWindowS) ++b;
    std::size_t from = a, to = b;
    if (from == to) {  // sparse records: the neighbours
      from = i == 0 ? 0 : i - 1;
      to = i + 1 == n ? n - 1 : i + 1;
    }
    NavRecord& r = (*records)[i];
    const double dt = (*records)[to].time_gps_sow - (*records)[from].time_gps_sow;
    if (!(dt > 0.0)) continue;
    const Eigen::Vector3d velocity_local = (poses[to].translation - poses[from].translation) / dt;
    const Eigen::Matrix3d local_from_nav =
        frame.LocalFromNavRotation(r.position.latitude_rad, r.position.longitude_rad);
    r.velocity_ned_mps = local_from_nav.transpose() * velocity_local;
    const Eigen::AngleAxisd delta(poses[from].rotation.transpose() * poses[to].rotation);
    r.angular_rate_body_radps = delta.axis() * (delta.angle() / dt);
  }
}

void WritePoseText(const std::string& path, const Trajectory& trajectory, TimeSystem time_system,
                   int gps_week, int leap_seconds) {
  std::string text = "# time x y z qx qy qz qw: local ENU frame at lat " +
                     std::to_string(RadToDeg(trajectory.frame().origin().latitude_rad)) + " lon " +
                     std::to_string(RadToDeg(trajectory.frame().origin().longitude_rad)) + " h " +
                     std::to_string(trajectory.frame().origin().height_m) + "; " +
                     (time_system == TimeSystem::kUnix ? "Unix" : "GPS seconds of week") +
                     " time\n";
  const double week_start_unix_s =
      static_cast<double>(static_cast<std::int64_t>(gps_week) * 604800 + 315964800 - leap_seconds);
  char line[256];
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const Rigid3d& pose = trajectory.local_from_body(i);
    const Eigen::Quaterniond q(pose.rotation);
    const double t = time_system == TimeSystem::kUnix ? week_start_unix_s + trajectory.time(i)
                                                      : trajectory.time(i);
    std::snprintf(line, sizeof(line), "%.9f %.9f %.9f %.9f %.15f %.15f %.15f %.15f\n", t,
                  pose.translation.x(), pose.translation.y(), pose.translation.z(), q.x(), q.y(),
                  q.z(), q.w());
    text += line;
  }
  WriteFileAtomically(path, text);
}

}  // namespace boresight

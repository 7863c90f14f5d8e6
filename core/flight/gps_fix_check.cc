#include "core/flight/gps_fix_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/geometry/geodesy.h"
#include "core/geometry/pose.h"

namespace boresight {
namespace {

constexpr double kMinSpeedMps = 1.0;        // a hovering drone's fixes say nothing of time
constexpr std::size_t kMinFixes = 5;        // to compare at a shift
constexpr std::size_t kMaxFixesUsed = 300;  // evenly spread over the flight
constexpr double kSearchS = 120.0;          // around each base shift
constexpr double kCoarseStepS = 0.25;
constexpr double kFineStepS = 0.01;
constexpr double kHalfHourS = 1800.0;
constexpr int kMaxHalfHours = 48;
constexpr double kGrossS = 0.5;       // smaller offsets are the solver's
constexpr double kMatchM = 10.0;      // a shift "fits" when the median distance is below
constexpr double kImprovement = 3.0;  // ... and this many times below the unshifted one

struct FixInLocal {
  double time_gps_sow;  // with the applied offset
  double x, y;          // local frame, m
};

// Median horizontal distance between the fixes and the trajectory at fix time + shift, and how
// many fixes were inside the trajectory (infinite distance when fewer than kMinFixes).
std::pair<double, std::size_t> MedianDistance(const std::vector<FixInLocal>& fixes,
                                              const Trajectory& trajectory, double shift_s,
                                              std::vector<double>* scratch) {
  scratch->clear();
  Trajectory::Cursor cursor(trajectory);
  for (const FixInLocal& f : fixes) {
    const double t = f.time_gps_sow + shift_s;
    if (!trajectory.Contains(t) || trajectory.InGap(t)) continue;
    const Eigen::Vector3d p = cursor.LocalFromBodyAt(t).translation;
    scratch->push_back(std::hypot(p.x() - f.x, p.y() - f.y));
  }
  if (scratch->size() < kMinFixes) return {std::numeric_limits<double>::infinity(), 0};
  auto mid = scratch->begin() + static_cast<std::ptrdiff_t>(scratch->size() / 2);
  std::nth_element(scratch->begin(), mid, scratch->end());
  return {*mid, scratch->size()};
}

std::string Seconds(double s, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%+.*f s", decimals, s);
  return buf;
}

std::string Metres(double m) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.1f m", m);
  return buf;
}

}  // namespace

std::string GpsFixComparison::BriefReport() const {
  if (!compared) return "$GPRMC fixes: too few while moving inside the trajectory to compare";
  std::string r = "$GPRMC fixes: " + std::to_string(fixes_used) + " compared, " +
                  Metres(median_distance_m) + " (median) from the trajectory";
  if (best_shift_s != 0.0) r += " at a shift of " + Seconds(best_shift_s, 2);
  return r;
}

GpsFixComparison CompareGpsFixesWithTrajectory(const std::vector<LidarGpsFix>& fixes,
                                               const Trajectory& trajectory,
                                               double lidar_time_offset_s) {
  GpsFixComparison result;
  if (trajectory.empty()) return result;
  std::vector<const LidarGpsFix*> moving;
  for (const LidarGpsFix& f : fixes) {
    if (f.speed_mps >= kMinSpeedMps && std::isfinite(f.time_gps_sow) &&
        std::isfinite(f.latitude_deg) && std::isfinite(f.longitude_deg)) {
      moving.push_back(&f);
    }
  }
  if (moving.size() < kMinFixes) return result;
  const std::size_t n = std::min(moving.size(), kMaxFixesUsed);
  std::vector<FixInLocal> local;
  local.reserve(n);
  const LocalTangentFrame& frame = trajectory.frame();
  for (std::size_t k = 0; k < n; ++k) {
    const LidarGpsFix& f = *moving[k * moving.size() / n];
    Geodetic g;
    g.latitude_rad = DegToRad(f.latitude_deg);
    g.longitude_rad = DegToRad(f.longitude_deg);
    g.height_m = frame.origin().height_m;
    const Eigen::Vector3d p = frame.LocalFromGeodetic(g);
    local.push_back({f.time_gps_sow + lidar_time_offset_s, p.x(), p.y()});
  }
  std::vector<double> scratch;
  double best_d = std::numeric_limits<double>::infinity();
  double best_shift = 0.0;
  std::size_t best_used = 0;
  auto consider = [&](double shift) {
    const auto [d, used] = MedianDistance(local, trajectory, shift, &scratch);
    if (d < best_d) {
      best_d = d;
      best_shift = shift;
      best_used = used;
    }
  };
  const double first = local.front().time_gps_sow, last = local.back().time_gps_sow;
  for (int h = -kMaxHalfHours; h <= kMaxHalfHours; ++h) {
    const double base = h * kHalfHourS;
    // Only bases that bring some fixes inside the trajectory.
    if (last + base + kSearchS < trajectory.start_time() ||
        first + base - kSearchS > trajectory.end_time()) {
      continue;
    }
    for (double s = -kSearchS; s <= kSearchS; s += kCoarseStepS) consider(base + s);
  }
  if (!std::isfinite(best_d)) return result;
  const double coarse = best_shift;
  for (double s = -2 * kCoarseStepS; s <= 2 * kCoarseStepS; s += kFineStepS) consider(coarse + s);
  result.compared = true;
  result.fixes_used = best_used;
  result.best_shift_s = std::round(best_shift / kFineStepS) * kFineStepS;
  result.median_distance_m = best_d;
  result.median_distance_at_zero_m = MedianDistance(local, trajectory, 0.0, &scratch).first;
  return result;
}

std::string GrossTimeOffsetProblem(const GpsFixComparison& c, int leap_seconds) {
  if (!c.compared || std::abs(c.best_shift_s) <= kGrossS || !(c.median_distance_m < kMatchM) ||
      c.median_distance_at_zero_m < kImprovement * std::max(c.median_distance_m, 1.0)) {
    return "";
  }
  std::string problem =
      "the LiDAR's own GPS fixes ($GPRMC) match the trajectory only when shifted by " +
      Seconds(c.best_shift_s, 2) + " (" + std::to_string(c.fixes_used) + " fixes, median " +
      Metres(c.median_distance_m) + " from it; unshifted " +
      (std::isfinite(c.median_distance_at_zero_m) ? Metres(c.median_distance_at_zero_m)
                                                  : std::string("none inside it")) +
      "): the LiDAR's times are off by that much, ";
  const double half_hours = std::round(c.best_shift_s / kHalfHourS);
  const double rest = c.best_shift_s - half_hours * kHalfHourS;
  const double whole = std::round(rest);
  const bool whole_seconds = std::abs(rest - whole) < 0.15 && whole != 0.0;
  if (half_hours != 0.0 && std::abs(rest) < kSearchS) {
    problem += "most likely a wrong hour or time zone (" + Seconds(half_hours * kHalfHourS, 0) +
               ") in the time the LiDAR was given";
    if (whole_seconds) {
      problem += ", and " + Seconds(whole, 0) + " of leap seconds (time.leap_seconds is " +
                 std::to_string(leap_seconds) + ")";
    }
  } else if (whole_seconds && std::abs(whole) <= 40) {
    problem += "most likely leap seconds: time.leap_seconds is " + std::to_string(leap_seconds) +
               " and the fixes say " + std::to_string(leap_seconds + static_cast<int>(whole)) +
               " (GPS - UTC has been 18 s since 2017)";
  } else {
    problem +=
        "most likely a LiDAR clock not synchronised to GPS time (check the PPS and NMEA "
        "wiring), or a wrong time.lidar_time_offset_s";
  }
  return problem;
}

}  // namespace boresight

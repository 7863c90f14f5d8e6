#include "core/util/gps_time.h"

#include <cmath>

namespace boresight {
namespace {

constexpr std::int64_t kUnixToGpsEpochWholeS = 315964800;  // 1980-01-06 in Unix time
constexpr std::int64_t kWeekS = 604800;

// Whole seconds since the GPS epoch -> seconds of week, for any sign.
double SecondsOfWeek(std::int64_t whole_s, double fraction_s) {
  std::int64_t sow = whole_s % kWeekS;
  if (sow < 0) sow += kWeekS;
  return static_cast<double>(sow) + fraction_s;
}

}  // namespace

std::string ToString(TimeSystem system) { return system == TimeSystem::kUnix ? "unix" : "gps-sow"; }

bool ParseTimeSystem(const std::string& text, TimeSystem* system) {
  if (text == "unix") {
    *system = TimeSystem::kUnix;
    return true;
  }
  if (text == "gps-sow") {
    *system = TimeSystem::kGpsSow;
    return true;
  }
  return false;
}

double GpsSecondsOfWeek(double seconds, TimeSystem system, int leap_seconds) {
  if (system == TimeSystem::kGpsSow || !std::isfinite(seconds)) return seconds;
  const double whole = std::floor(seconds);
  if (std::fabs(whole) > 9.0e15) return seconds;  // beyond int64 seconds: not a time
  return SecondsOfWeek(static_cast<std::int64_t>(whole) - kUnixToGpsEpochWholeS + leap_seconds,
                       seconds - whole);
}

double GpsSecondsOfWeekFromNanoseconds(std::int64_t nanoseconds, TimeSystem system,
                                       int leap_seconds) {
  std::int64_t whole = nanoseconds / 1000000000;
  std::int64_t rest = nanoseconds % 1000000000;
  if (rest < 0) {
    rest += 1000000000;
    --whole;
  }
  if (system == TimeSystem::kGpsSow) return static_cast<double>(whole) + rest * 1e-9;
  return SecondsOfWeek(whole - kUnixToGpsEpochWholeS + leap_seconds, rest * 1e-9);
}

}  // namespace boresight

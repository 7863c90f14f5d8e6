#pragma once
// Time systems of absolute times in users' files (ROS stamps, PCD time fields, pose files) and
// their conversion to GPS seconds of week, boresight's time base (core/geometry/pose.h).

#include <cstdint>
#include <string>

namespace boresight {

// Absolute times: how a time in seconds becomes GPS seconds of week.
enum class TimeSystem {
  kUnix,    // UTC seconds since 1970 (ROS stamps, most drivers): + leap seconds
  kGpsSow,  // already GPS seconds of week
};
// "unix", "gps-sow". ParseTimeSystem returns false for other text.
std::string ToString(TimeSystem system);
bool ParseTimeSystem(const std::string& text, TimeSystem* system);
// GPS seconds of week of `seconds` in `system`. For Unix time the whole and fractional seconds
// are handled apart so that no precision is lost beyond the input's own.
double GpsSecondsOfWeek(double seconds, TimeSystem system, int leap_seconds);
// The same for an integer count of nanoseconds (e.g. a ROS stamp).
double GpsSecondsOfWeekFromNanoseconds(std::int64_t nanoseconds, TimeSystem system,
                                       int leap_seconds);

}  // namespace boresight

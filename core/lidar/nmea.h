#pragma once
// NMEA $GPRMC sentences (as Velodyne position packets carry them) and the conversion of
// Velodyne "microseconds past the hour" into GPS seconds of week.

#include <cstdint>
#include <string>

namespace boresight {

// One $GPRMC fix. Time is UTC.
struct GprmcFix {
  int year = 2000;             // four digits (NMEA two-digit years are taken as 2000-2099)
  int month = 1;               // 1..12
  int day = 1;                 // 1..31
  int hour = 0;                // 0..23
  int minute = 0;              // 0..59
  double second = 0.0;         // 0..<61
  bool valid = true;           // status 'A' (true) or 'V' (false)
  double latitude_deg = 0.0;   // north positive
  double longitude_deg = 0.0;  // east positive
  double speed_knots = 0.0;    // speed over ground
  double course_deg = 0.0;     // track made good, from true north
  // Seconds since 1970-01-01 00:00:00 UTC (no leap seconds, like POSIX time).
  double UnixSeconds() const;
};

// XOR of the characters between '$' and '*', as two upper-case hex digits.
std::string NmeaChecksum(const std::string& body);

// "$GPRMC,hhmmss.ss,A,ddmm.mmmmm,N,dddmm.mmmmm,E,s.sss,c.c,ddmmyy,,,A*hh\r\n".
std::string FormatGprmc(const GprmcFix& fix);

// Parses a $GPRMC (or $GNRMC) sentence; trailing NULs, CR and LF are ignored. A checksum,
// when present, must match. Returns false and says why in *problem for anything else.
bool ParseGprmc(const std::string& sentence, GprmcFix* fix, std::string* problem);

// Days since 1970-01-01 of a proleptic Gregorian date.
std::int64_t DaysFromCivil(int year, int month, int day);

constexpr double kKnotsPerMps = 3600.0 / 1852.0;  // NMEA speeds are in knots
constexpr double kUnixToGpsEpochS = 315964800.0;  // 1980-01-06 00:00:00 UTC in Unix time
constexpr double kSecondsPerWeek = 604800.0;

// GPS seconds of week of a UTC instant given as Unix seconds; gps = utc + leap_seconds.
double GpsSecondsOfWeekFromUnix(double unix_utc_s, int leap_seconds);

// The UTC instant (Unix seconds) whose "microseconds past the hour" is `us_past_hour` and
// which lies nearest to `reference_unix_utc_s` (which must be within +-30 min of it).
double ResolveMicrosecondsPastHour(double us_past_hour, double reference_unix_utc_s);

}  // namespace boresight

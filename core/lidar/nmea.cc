#include "core/lidar/nmea.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace boresight {
namespace {

std::vector<std::string> SplitFields(const std::string& s) {
  std::vector<std::string> fields;
  std::string current;
  for (char c : s) {
    if (c == ',') {
      fields.push_back(current);
      current.clear();
    } else {
      current.push_back(c);
    }
  }
  fields.push_back(current);
  return fields;
}

bool ParseDouble(const std::string& s, double* value) {
  if (s.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(*value);
}

bool AllDigits(const std::string& s, std::size_t count) {
  if (s.size() < count) return false;
  for (std::size_t i = 0; i < count; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
  }
  return true;
}

int TwoDigits(const std::string& s, std::size_t pos) {
  return (s[pos] - '0') * 10 + (s[pos + 1] - '0');
}

// "ddmm.mmmm" / "dddmm.mmmm" -> degrees.
bool ParseAngle(const std::string& s, int degree_digits, double* deg) {
  if (!AllDigits(s, degree_digits)) return false;
  double minutes = 0.0;
  if (!ParseDouble(s.substr(degree_digits), &minutes) || minutes < 0.0 || minutes >= 60.0) {
    return false;
  }
  *deg = std::atoi(s.substr(0, degree_digits).c_str()) + minutes / 60.0;
  return true;
}

std::string FormatAngle(double deg, int degree_digits, char positive, char negative) {
  const char hemisphere = deg < 0.0 ? negative : positive;
  double a = std::fabs(deg);
  int whole = static_cast<int>(a);
  double minutes = (a - whole) * 60.0;
  // Round to the printed precision first so that 59.999995 does not print as 60.00000.
  minutes = std::round(minutes * 1e5) / 1e5;
  if (minutes >= 60.0) {
    minutes -= 60.0;
    ++whole;
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%0*d%08.5f,%c", degree_digits, whole, minutes, hemisphere);
  return buf;
}

}  // namespace

double GprmcFix::UnixSeconds() const {
  return static_cast<double>(DaysFromCivil(year, month, day)) * 86400.0 + hour * 3600.0 +
         minute * 60.0 + second;
}

std::int64_t DaysFromCivil(int year, int month, int day) {
  // Howard Hinnant's days_from_civil algorithm.
  const std::int64_t y = static_cast<std::int64_t>(year) - (month <= 2 ? 1 : 0);
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const std::int64_t yoe = y - era * 400;
  const std::int64_t mp = (month + 9) % 12;
  const std::int64_t doy = (153 * mp + 2) / 5 + day - 1;
  const std::int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

std::string NmeaChecksum(const std::string& body) {
  unsigned char sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char buf[3];
  std::snprintf(buf, sizeof(buf), "%02X", sum);
  return buf;
}

std::string FormatGprmc(const GprmcFix& fix) {
  // Round the time to centiseconds once, carrying into minutes and hours (not days: callers
  // give a second below 59.995 or accept the clamp).
  long centis = std::lround(fix.second * 100.0);
  if (centis > 5999) centis = 5999;
  char time_buf[48];
  std::snprintf(time_buf, sizeof(time_buf), "%02d%02d%02ld.%02ld", fix.hour, fix.minute,
                centis / 100, centis % 100);
  char date_buf[40];
  std::snprintf(date_buf, sizeof(date_buf), "%02d%02d%02d", fix.day, fix.month, fix.year % 100);
  char motion_buf[48];
  std::snprintf(motion_buf, sizeof(motion_buf), "%.3f,%.1f", fix.speed_knots, fix.course_deg);
  const std::string body = std::string("GPRMC,") + time_buf + "," + (fix.valid ? "A" : "V") + "," +
                           FormatAngle(fix.latitude_deg, 2, 'N', 'S') + "," +
                           FormatAngle(fix.longitude_deg, 3, 'E', 'W') + "," + motion_buf + "," +
                           date_buf + ",,," + (fix.valid ? "A" : "N");
  return "$" + body + "*" + NmeaChecksum(body) + "\r\n";
}

bool ParseGprmc(const std::string& sentence_in, GprmcFix* fix, std::string* problem) {
  std::string s = sentence_in;
  while (!s.empty() &&
         (s.back() == '\0' || s.back() == '\r' || s.back() == '\n' || s.back() == ' ')) {
    s.pop_back();
  }
  auto fail = [&](const std::string& why) {
    if (problem) *problem = why;
    return false;
  };
  if (s.size() < 7 || s[0] != '$') return fail("not an NMEA sentence (no leading '$')");
  const std::string talker_type = s.substr(1, 5);
  if (talker_type != "GPRMC" && talker_type != "GNRMC") {
    return fail("not a $GPRMC sentence");
  }
  std::string body = s.substr(1);
  const std::size_t star = body.find('*');
  if (star != std::string::npos) {
    const std::string given = body.substr(star + 1);
    body = body.substr(0, star);
    if (given.size() < 2) return fail("truncated NMEA checksum");
    std::string given_upper = given.substr(0, 2);
    for (char& c : given_upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const std::string expected = NmeaChecksum(body);
    if (given_upper != expected) {
      return fail("NMEA checksum mismatch (sentence says " + given.substr(0, 2) + ", computed " +
                  expected + ")");
    }
  }
  const std::vector<std::string> f = SplitFields(body);
  if (f.size() < 10) return fail("$GPRMC has " + std::to_string(f.size()) + " fields, need 10");
  GprmcFix out;
  // Time hhmmss[.ss]
  if (!AllDigits(f[1], 6)) return fail("bad $GPRMC time '" + f[1] + "'");
  out.hour = TwoDigits(f[1], 0);
  out.minute = TwoDigits(f[1], 2);
  if (!ParseDouble(f[1].substr(4), &out.second)) return fail("bad $GPRMC time '" + f[1] + "'");
  if (out.hour > 23 || out.minute > 59 || out.second >= 61.0) {
    return fail("$GPRMC time out of range '" + f[1] + "'");
  }
  if (f[2] != "A" && f[2] != "V") return fail("bad $GPRMC status '" + f[2] + "'");
  out.valid = f[2] == "A";
  if (!f[3].empty() || !f[4].empty()) {
    if (!ParseAngle(f[3], 2, &out.latitude_deg) || (f[4] != "N" && f[4] != "S")) {
      return fail("bad $GPRMC latitude '" + f[3] + "," + f[4] + "'");
    }
    if (f[4] == "S") out.latitude_deg = -out.latitude_deg;
  }
  if (!f[5].empty() || !f[6].empty()) {
    if (!ParseAngle(f[5], 3, &out.longitude_deg) || (f[6] != "E" && f[6] != "W")) {
      return fail("bad $GPRMC longitude '" + f[5] + "," + f[6] + "'");
    }
    if (f[6] == "W") out.longitude_deg = -out.longitude_deg;
  }
  if (!f[7].empty() && !ParseDouble(f[7], &out.speed_knots)) {
    return fail("bad $GPRMC speed '" + f[7] + "'");
  }
  if (!f[8].empty() && !ParseDouble(f[8], &out.course_deg)) {
    return fail("bad $GPRMC course '" + f[8] + "'");
  }
  if (f[9].size() != 6 || !AllDigits(f[9], 6)) return fail("bad $GPRMC date '" + f[9] + "'");
  out.day = TwoDigits(f[9], 0);
  out.month = TwoDigits(f[9], 2);
  out.year = 2000 + TwoDigits(f[9], 4);
  if (out.day < 1 || out.day > 31 || out.month < 1 || out.month > 12) {
    return fail("$GPRMC date out of range '" + f[9] + "'");
  }
  *fix = out;
  return true;
}

double GpsSecondsOfWeekFromUnix(double unix_utc_s, int leap_seconds) {
  const double gps_s = unix_utc_s - kUnixToGpsEpochS + leap_seconds;
  const double weeks = std::floor(gps_s / kSecondsPerWeek);
  return gps_s - weeks * kSecondsPerWeek;
}

double ResolveMicrosecondsPastHour(double us_past_hour, double reference_unix_utc_s) {
  const double hour_start = std::floor(reference_unix_utc_s / 3600.0) * 3600.0;
  double best = hour_start + us_past_hour * 1e-6;
  double best_distance = std::fabs(best - reference_unix_utc_s);
  for (double shift : {-3600.0, 3600.0}) {
    const double candidate = hour_start + shift + us_past_hour * 1e-6;
    const double distance = std::fabs(candidate - reference_unix_utc_s);
    if (distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

}  // namespace boresight

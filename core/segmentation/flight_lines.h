#pragma once
// Segmentation of a flight into flight lines: stretches of steady heading and steady height
// (thesis section 4.2). Turns, climbs and hovering are left out.

#include <string>
#include <vector>

#include "core/nav/nav_record.h"

namespace boresight {

struct SegmentationOptions {
  double max_heading_deviation_deg = 5.0;  // |heading - line's mean heading| allowed, deg
  double max_heading_rate_degps = 3.0;     // heading rate above which a record is a turn, deg/s
  double max_height_deviation_m = 2.0;     // |height - line's mean height| allowed, m
  double max_vertical_rate_mps = 0.5;      // vertical speed above which a record is a climb, m/s
  double min_speed_mps = 1.0;              // slower records (hover, take-off) are no line, m/s
  double min_duration_s = 5.0;             // shorter stretches are dropped, s
  double rate_window_s = 1.0;              // window over which rates are measured, s
  double trim_s = 0.5;                     // trimmed from both ends of every line, s

  void Check() const;  // throws Error naming the bad field
};

struct FlightLine {
  int id = 0;                     // 0, 1, ... in time order
  double begin_time_gps_sow = 0;  // first record of the line, GPS seconds of week
  double end_time_gps_sow = 0;    // last record, GPS seconds of week
  double heading_deg = 0;         // circular mean of the platform heading, (-180, 180]
  double height_m = 0;            // mean ellipsoidal height, m
  double mean_speed_mps = 0;      // mean horizontal speed, m/s
  double length_m = 0;            // horizontal path length, m
  std::size_t record_count = 0;   // trajectory records inside the line
  std::size_t point_count = 0;    // LiDAR points inside the time span (0 until counted)

  double DurationS() const { return end_time_gps_sow - begin_time_gps_sow; }
  bool Contains(double time_gps_sow) const {
    return time_gps_sow >= begin_time_gps_sow && time_gps_sow <= end_time_gps_sow;
  }
};

struct SegmentationResult {
  std::vector<FlightLine> lines;
  std::size_t record_count = 0;      // trajectory records examined
  std::size_t records_in_lines = 0;  // of which inside a line
  std::string BriefReport() const;   // one line per flight line
};

// Splits a time-sorted trajectory into flight lines. Heading comparisons are wrap-safe.
// Throws Error on bad options or an unsorted trajectory.
SegmentationResult SegmentFlightLines(const std::vector<NavRecord>& records,
                                      const SegmentationOptions& options);

// Fills FlightLine::point_count from time-sorted point times (binary search).
template <typename TimeAt>
void CountPointsPerLine(std::size_t point_count, TimeAt time_at, std::vector<FlightLine>* lines);

// The turns and transits between consecutive lines (at most `max_duration_s` long), as
// FlightLines with ids kTurnIdBase + k (heading, height and speed left 0), spans strictly
// between the lines' so that lines and turns can be built into clouds together.
constexpr int kTurnIdBase = 1000;
std::vector<FlightLine> TurnsBetween(const std::vector<FlightLine>& lines, double max_duration_s);
inline bool IsTurnId(int id) { return id >= kTurnIdBase; }

// Index range [begin, end) of the time-sorted points inside a line's time span.
struct IndexRange {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::size_t size() const { return end - begin; }
};
template <typename TimeAt>
IndexRange PointRangeOfLine(std::size_t point_count, TimeAt time_at, const FlightLine& line);

// ---------------------------------------------------------------------------------------
template <typename TimeAt>
IndexRange PointRangeOfLine(std::size_t point_count, TimeAt time_at, const FlightLine& line) {
  auto lower = [&](double t) {
    std::size_t lo = 0, hi = point_count;
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (time_at(mid) < t) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    return lo;
  };
  IndexRange range;
  range.begin = lower(line.begin_time_gps_sow);
  std::size_t lo = range.begin, hi = point_count;  // first index with time > end
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (time_at(mid) <= line.end_time_gps_sow) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  range.end = lo;
  return range;
}

template <typename TimeAt>
void CountPointsPerLine(std::size_t point_count, TimeAt time_at, std::vector<FlightLine>* lines) {
  for (FlightLine& line : *lines)
    line.point_count = PointRangeOfLine(point_count, time_at, line).size();
}

}  // namespace boresight

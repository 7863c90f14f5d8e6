#include "core/segmentation/flight_lines.h"

#include <cmath>
#include <sstream>

#include "core/geometry/pose.h"
#include "core/util/error.h"

namespace boresight {
namespace {

double HorizontalSpeed(const NavRecord& r) { return r.velocity_ned_mps.head<2>().norm(); }

// Running circular mean of headings.
struct HeadingMean {
  double s = 0, c = 0;
  int n = 0;
  void Add(double h) {
    s += std::sin(h);
    c += std::cos(h);
    ++n;
  }
  double Mean() const { return std::atan2(s, c); }
};

}  // namespace

void SegmentationOptions::Check() const {
  Require(max_heading_deviation_deg > 0, "segmentation.max_heading_deviation_deg must be > 0");
  Require(max_heading_rate_degps > 0, "segmentation.max_heading_rate_degps must be > 0");
  Require(max_height_deviation_m > 0, "segmentation.max_height_deviation_m must be > 0");
  Require(max_vertical_rate_mps > 0, "segmentation.max_vertical_rate_mps must be > 0");
  Require(min_speed_mps >= 0, "segmentation.min_speed_mps must be >= 0");
  Require(min_duration_s > 0, "segmentation.min_duration_s must be > 0");
  Require(rate_window_s > 0, "segmentation.rate_window_s must be > 0");
  Require(trim_s >= 0, "segmentation.trim_s must be >= 0");
}

std::string SegmentationResult::BriefReport() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  s << lines.size() << " flight lines (" << records_in_lines << " of " << record_count
    << " trajectory records)\n";
  for (const FlightLine& l : lines) {
    s << "  line " << l.id << ": " << l.begin_time_gps_sow << " .. " << l.end_time_gps_sow
      << " s, heading " << l.heading_deg << " deg, height " << l.height_m << " m, " << l.length_m
      << " m long, " << l.point_count << " points\n";
  }
  return s.str();
}

SegmentationResult SegmentFlightLines(const std::vector<NavRecord>& records,
                                      const SegmentationOptions& options) {
  options.Check();
  SegmentationResult result;
  result.record_count = records.size();
  const std::size_t n = records.size();
  for (std::size_t i = 1; i < n; ++i) {
    Require(records[i].time_gps_sow > records[i - 1].time_gps_sow,
            "segmentation: trajectory times are not strictly increasing at record " +
                std::to_string(i));
  }
  if (n < 3) return result;

  // Steady mask: heading rate and vertical rate over a centred window, and speed.
  std::vector<char> steady(n, 0);
  std::size_t lo = 0, hi = 0;
  const double half = 0.5 * options.rate_window_s;
  const double max_rate = DegToRad(options.max_heading_rate_degps);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = records[i].time_gps_sow;
    while (records[lo].time_gps_sow < t - half) ++lo;
    while (hi + 1 < n && records[hi + 1].time_gps_sow <= t + half) ++hi;
    const double dt = records[hi].time_gps_sow - records[lo].time_gps_sow;
    if (dt <= 0) continue;
    const double heading_rate =
        std::abs(WrapAngleRad(records[hi].heading_rad - records[lo].heading_rad)) / dt;
    const double vertical_rate =
        std::abs(records[hi].position.height_m - records[lo].position.height_m) / dt;
    steady[i] = heading_rate <= max_rate && vertical_rate <= options.max_vertical_rate_mps &&
                HorizontalSpeed(records[i]) >= options.min_speed_mps;
  }

  const double max_dev = DegToRad(options.max_heading_deviation_deg);
  auto finish = [&](std::size_t begin, std::size_t end) {  // [begin, end)
    if (end <= begin + 1) return;
    // Trim both ends.
    const double t_begin = records[begin].time_gps_sow + options.trim_s;
    const double t_end = records[end - 1].time_gps_sow - options.trim_s;
    if (t_end - t_begin < options.min_duration_s) return;
    FlightLine line;
    line.id = static_cast<int>(result.lines.size());
    line.begin_time_gps_sow = t_begin;
    line.end_time_gps_sow = t_end;
    HeadingMean mean;
    double height = 0, speed = 0;
    std::size_t count = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const double t = records[k].time_gps_sow;
      if (t < t_begin || t > t_end) continue;
      mean.Add(records[k].heading_rad);
      height += records[k].position.height_m;
      speed += HorizontalSpeed(records[k]);
      ++count;
    }
    if (count == 0) return;
    line.heading_deg = RadToDeg(mean.Mean());
    line.height_m = height / count;
    line.mean_speed_mps = speed / count;
    line.length_m = line.mean_speed_mps * line.DurationS();
    line.record_count = count;
    result.records_in_lines += count;
    result.lines.push_back(line);
  };

  std::size_t i = 0;
  while (i < n) {
    if (!steady[i]) {
      ++i;
      continue;
    }
    const std::size_t begin = i;
    HeadingMean mean;
    double height_sum = 0;
    std::size_t count = 0;
    while (i < n && steady[i]) {
      const double h = records[i].heading_rad;
      const double z = records[i].position.height_m;
      if (count > 0 && (std::abs(WrapAngleRad(h - mean.Mean())) > max_dev ||
                        std::abs(z - height_sum / count) > options.max_height_deviation_m)) {
        break;
      }
      mean.Add(h);
      height_sum += z;
      ++count;
      ++i;
    }
    finish(begin, i);
  }
  return result;
}

std::vector<FlightLine> TurnsBetween(const std::vector<FlightLine>& lines, double max_duration_s) {
  std::vector<FlightLine> turns;
  constexpr double kEdgeS = 1e-6;  // keeps the spans apart from the lines'
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    const double begin = lines[i].end_time_gps_sow + kEdgeS;
    const double end = lines[i + 1].begin_time_gps_sow - kEdgeS;
    if (!(end > begin) || end - begin > max_duration_s) continue;
    FlightLine turn;
    turn.id = kTurnIdBase + static_cast<int>(turns.size());
    turn.begin_time_gps_sow = begin;
    turn.end_time_gps_sow = end;
    turns.push_back(turn);
  }
  return turns;
}

}  // namespace boresight

#pragma once
// The LiDAR's own GNSS fixes (Velodyne $GPRMC) against the trajectory: a gross time offset
// between the two clocks (a leap-second mistake, a wrong hour or time zone, a LiDAR clock
// without PPS) shows as the fixes matching the trajectory only when shifted in time. The
// solver estimates small offsets (solver.time_offset_range_s, +-50 ms); this finds the large
// ones before any work, to a few tenths of a second (the fixes are metre-level autonomous
// GNSS positions, compared where the drone moves faster than 1 m/s).

#include <cstddef>
#include <string>
#include <vector>

#include "core/lidar/lidar_reader.h"
#include "core/nav/trajectory.h"

namespace boresight {

struct GpsFixComparison {
  bool compared = false;           // enough moving fixes inside the trajectory (>= 5)
  std::size_t fixes_used = 0;      // at the best shift
  double best_shift_s = 0.0;       // trajectory time = fix time + applied offset + best_shift_s
  double median_distance_m = 0.0;  // horizontal, fix to trajectory, at the best shift
  double median_distance_at_zero_m = 0.0;  // ... with no shift (infinite: no overlap)
  // One line for logs: "$GPRMC fixes: 212 compared, 0.8 m from the trajectory" or the shift.
  std::string BriefReport() const;
};

// Compares `fixes` (in the LiDAR's time base) with `trajectory` after adding
// `lidar_time_offset_s` to their times. Tries shifts within +-120 s of 0 and of every whole
// half hour up to +-24 h.
GpsFixComparison CompareGpsFixesWithTrajectory(const std::vector<LidarGpsFix>& fixes,
                                               const Trajectory& trajectory,
                                               double lidar_time_offset_s);

// Empty when the comparison shows no gross offset (none beyond 0.5 s that fits the fixes at
// least 3x better than no shift and within 10 m); else the problem, with its likely cause
// (whole seconds: leap seconds, given `leap_seconds`; whole half hours: the hour or time
// zone; anything else: the LiDAR clock's synchronisation).
std::string GrossTimeOffsetProblem(const GpsFixComparison& comparison, int leap_seconds);

}  // namespace boresight

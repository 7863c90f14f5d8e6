// The CLI's summary of a calibration result (CalibrationResult::BriefReport): the estimate
// with its 1 sigma and information floor, the time offset, the trajectory correction per line,
// the split test and the observability advice.
#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/pipeline/pipeline.h"

namespace boresight {

std::string CalibrationResult::BriefReport() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  if (!usable) {
    s << "NO calibration: " << message << "\n";
    return s.str();
  }
  s << "calibrated body_from_lidar (" << history.size() << " rounds, " << solve.point_count
    << " points on " << solve.group_count << " planes in " << lines.size() << " lines, "
    << solve.outliers_rejected << " far from their plane left out; residual rms "
    << std::setprecision(1) << solve.residuals_after.rms_m * 1000 << " mm):\n";
  const auto sigma = solve.Sigma();
  // The information floor beside a 1 sigma, at the sigma's precision.
  auto floor_of = [&](int i, int precision) {
    if (!information_floor.computed || std::isnan(information_floor.sigma(i))) return;
    std::ostringstream f;
    f.setf(std::ios::fixed);
    f.precision(precision + 2);
    f << "  [floor " << information_floor.sigma(i) << "]";
    s << f.str();
  };
  for (int i = 0; i < 6; ++i) {
    s.precision(4);
    s << "  " << Extrinsics::ParameterName(i) << ": " << estimate[i] << " +- " << sigma[i];
    floor_of(i, 4);
    s << "   (initial " << initial[i] << ")"
      << (solve.observability.parameters[i].determined ? "" : "  NOT DETERMINED") << "\n";
  }
  s.precision(5);
  s << "  lidar_time_offset_s: " << lidar_time_offset_s;
  if (solve.time_offset_estimated) {
    s << " +- " << sigma[kTimeOffsetIndex];
    floor_of(kTimeOffsetIndex, 5);
    s << "   (initial " << initial_lidar_time_offset_s << ")"
      << (solve.observability.parameters[kTimeOffsetIndex].determined ? "" : "  NOT DETERMINED");
  } else {
    s << "   (held)";
  }
  s << "\n";
  if (!lidar_clock_check.empty()) s << "  LiDAR clock: " << lidar_clock_check << "\n";
  if (information_floor.computed) {
    s << "  [floor]: the best 1 sigma this flight could give (Cramer-Rao bound from "
      << information_floor.points << " points on the planes, range noise " << std::setprecision(1)
      << information_floor.noise.range_sigma_m * 1000 << " mm, INS noise per record";
    const FloorNoise& n = information_floor.noise;
    if (n.Slow()) {
      s << ", and the slow INS error the solver assumes: " << n.slow_position_sigma_m * 100
        << " cm, " << std::setprecision(3) << n.slow_roll_pitch_sigma_deg << " / "
        << n.slow_heading_sigma_deg << " deg, " << std::setprecision(0) << n.slow_correlation_time_s
        << " s";
    }
    s << "); far below the 1 sigma, the processing loses information; close to it, only "
         "another flight does better.\n";
  }
  if (!solve.trajectory.lines.empty()) {
    s << "  INS position correction per line (mean e/n/u, largest, 1 sigma; mm):";
    s.precision(0);
    for (const TrajectoryCorrection::Line& l : solve.trajectory.lines) {
      s << "\n    line " << l.line_id << ": " << l.mean_m.x() * 1000 << " / " << l.mean_m.y() * 1000
        << " / " << l.mean_m.z() * 1000 << ", " << l.max_m * 1000 << ", " << l.sigma_m * 1000;
    }
    s << "\n";
  }
  if (options.split_test) s << "  " << split_test.Summary() << "\n";
  s << solve.observability.Summary();
  return s.str();
}

}  // namespace boresight

#pragma once
// The INS position correction the solver estimated (solver.trajectory_correction), drawn for
// the HTML report: an inline SVG of east, north and up at every knot against flight time, with
// the knots' 1 sigma band and the flight lines shaded, and a table of the per-line figures.

#include <QString>
#include <vector>

#include "core/calibration/extrinsics_solver.h"
#include "core/segmentation/flight_lines.h"

namespace boresight::ui {

// Empty when the correction is empty (off, or no knots).
QString TrajectoryCorrectionSvg(const TrajectoryCorrection& correction,
                                const std::vector<FlightLine>& lines);
QString TrajectoryCorrectionTableHtml(const TrajectoryCorrection& correction);

}  // namespace boresight::ui

#pragma once
// The strip-difference map: how well overlapping flight lines agree in height, cell by cell,
// for given extrinsics (a surveyor's swath-to-swath check, as LP360's and TerraMatch's QC
// views show it).
//
// The plan (local ENU east, north) is cut into square cells of cell_size_m, cell (ix, iy)
// covering [ix s, (ix + 1) s) x [iy s, (iy + 1) s). In each cell, the points of each line
// (georeferenced with the given body_from_lidar) are fitted with a plane
//   up = h + a (east - centre_east) + b (north - centre_north)        (least squares in up)
// The fit counts only when it is planar and near-horizontal:
//   - at least min_points_per_line points,
//   - spread over the cell (the smaller eigenvalue of their plan covariance at least
//     (0.1 cell_size_m)^2, so the height at the centre is not extrapolated from a sliver),
//   - slope at most max_slope_deg: on a slope s a horizontal offset d reads as a height
//     difference d tan(s), so only smooth near-horizontal ground and flat roofs are kept, as
//     swath-to-swath accuracy checks do (walls and steep roofs are left out),
//   - perpendicular RMS of the points about the plane at most max_plane_rms_m (no vegetation,
//     edges or mixed surfaces).
// Every cell where two or more lines have such a fit gives, for each pair of them (a < b by
// line id), dz = h_b - h_a: line b's surface minus line a's at the cell centre.
//
// Before and after: with misaligned extrinsics a line is not even consistent with itself (its
// beams see the same ground at different heights), so few cells pass the planarity test and
// a map of those alone would hide the misalignment. The "before" map is therefore measured on
// the cells of a reference map (the calibrated one): the same (cell, line pair)s, each line's
// plane fitted with the same count and spread tests but no RMS or slope test, so both RMS
// values are over the same ground.
//
// Memory is per (line, cell) with points, not per point: lines are georeferenced one at a
// time into running sums. Run time ~30 ns per point.

#include <cstddef>
#include <limits>
#include <vector>

#include "core/geometry/pose.h"
#include "core/segmentation/line_cloud.h"
#include "core/util/progress.h"

namespace boresight {

struct StripDifferenceOptions {
  double cell_size_m = 1.0;       // side of a square cell in plan, m
  int min_points_per_line = 8;    // points of one line a cell needs for its fit
  double max_plane_rms_m = 0.03;  // perpendicular RMS about the fitted plane, m
  double max_slope_deg = 20.0;    // of the fitted plane from horizontal, deg

  void Check() const;  // throws Error naming the bad field
};

// One line pair in one cell.
struct CellDifference {
  int ix = 0;      // cell column: east in [ix, ix + 1) * cell_size_m
  int iy = 0;      // cell row: north in [iy, iy + 1) * cell_size_m
  int line_a = 0;  // flight line ids, line_a < line_b
  int line_b = 0;
  double dz_m = 0.0;  // line b's surface height minus line a's at the cell centre, m
};

struct LinePairDifference {
  int line_a = 0;
  int line_b = 0;
  std::size_t cells = 0;
  double mean_m = 0.0;  // mean dz over the pair's cells, m
  double rms_m = 0.0;   // root mean square of dz, m
};

// Why (line, cell) fits were left out (each line with points in a cell counts once).
struct CellFitCounts {
  std::size_t accepted = 0;
  std::size_t too_few_points = 0;
  std::size_t not_spread = 0;  // points in a sliver of the cell
  std::size_t too_steep = 0;
  std::size_t not_planar = 0;  // RMS above max_plane_rms_m
};

struct StripDifferenceMap {
  double cell_size_m = 1.0;
  std::vector<CellDifference> cells;      // sorted by (iy, ix, line_a, line_b)
  std::vector<LinePairDifference> pairs;  // the pairs with cells, sorted by (line_a, line_b)
  CellFitCounts fits;
  std::size_t map_cells = 0;        // distinct cells with at least one pair
  bool on_reference_cells = false;  // measured on a reference map's cells
  // Over every (cell, pair), m; NaN when there is none.
  double mean_m = std::numeric_limits<double>::quiet_NaN();
  double rms_m = std::numeric_limits<double>::quiet_NaN();

  bool empty() const { return cells.empty(); }
  // Plan centre of a cell, local ENU (east, north), m.
  double CentreEastM(int ix) const { return (ix + 0.5) * cell_size_m; }
  double CentreNorthM(int iy) const { return (iy + 0.5) * cell_size_m; }
};

// The map of `clouds` georeferenced with `body_from_lidar` (their poses as they are). With
// `reference_cells`, only its (cell, line pair)s are measured, without the RMS and slope
// tests (see above; its cell size must be options.cell_size_m). With a finite
// `time_offset_correction_s` the points are posed at that LiDAR time offset correction
// (RePoseLineCloud on a copy of one line at a time), as a calibration that moved the time
// offset georeferences them. Polls `progress` for cancellation (throws Cancelled). Throws
// Error on bad options.
StripDifferenceMap ComputeStripDifferenceMap(
    const std::vector<LineCloud>& clouds, const Rigid3d& body_from_lidar,
    const StripDifferenceOptions& options, ProgressSink* progress = nullptr,
    const StripDifferenceMap* reference_cells = nullptr,
    double time_offset_correction_s = std::numeric_limits<double>::quiet_NaN());

// A histogram of dz: `bins` equal bins over [-half_range_m, half_range_m]; values outside
// fall into the end bins (so counts sum to the cells).
struct DifferenceHistogram {
  double first_edge_m = 0.0;
  double bin_width_m = 0.0;
  std::vector<std::size_t> counts;
};
DifferenceHistogram HistogramOf(const std::vector<CellDifference>& cells, double half_range_m,
                                int bins);

// Mean and RMS of the dz of `cells` (NaN for none), m.
void MeanAndRms(const std::vector<CellDifference>& cells, double* mean_m, double* rms_m);

}  // namespace boresight

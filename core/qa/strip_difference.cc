#include "core/qa/strip_difference.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "core/qa/posed_line.h"
#include "core/util/error.h"

namespace boresight {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::uint64_t CellKey(int ix, int iy) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(iy)) << 32) |
         static_cast<std::uint32_t>(ix);
}
int CellX(std::uint64_t key) { return static_cast<int>(static_cast<std::uint32_t>(key)); }
int CellY(std::uint64_t key) { return static_cast<int>(static_cast<std::uint32_t>(key >> 32)); }

// Running sums of one line's points in one cell: plan coordinates relative to the cell
// centre, heights relative to the first point's (so the sums keep their precision).
struct CellSums {
  std::size_t n = 0;
  double z_ref = 0.0;
  double x = 0, y = 0, z = 0, xx = 0, xy = 0, yy = 0, xz = 0, yz = 0, zz = 0;

  void Add(double dx, double dy, double up) {
    if (n == 0) z_ref = up;
    const double dz = up - z_ref;
    ++n;
    x += dx;
    y += dy;
    z += dz;
    xx += dx * dx;
    xy += dx * dy;
    yy += dy * dy;
    xz += dx * dz;
    yz += dy * dz;
    zz += dz * dz;
  }
};

enum class Fit { kAccepted, kTooFew, kNotSpread, kTooSteep, kNotPlanar };

// The plane fit of one (line, cell); on kAccepted `height_m` is its height at the centre.
// `gate_surface`: also the slope and RMS tests.
Fit FitCell(const CellSums& s, const StripDifferenceOptions& options, bool gate_surface,
            double* height_m) {
  if (s.n < static_cast<std::size_t>(options.min_points_per_line) || s.n < 3) return Fit::kTooFew;
  const double n = static_cast<double>(s.n);
  const double mx = s.x / n, my = s.y / n;
  Eigen::Matrix2d plan_cov;
  plan_cov << s.xx / n - mx * mx, s.xy / n - mx * my, s.xy / n - mx * my, s.yy / n - my * my;
  const double min_spread = 0.1 * options.cell_size_m;
  const double min_eigen =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(plan_cov, Eigen::EigenvaluesOnly)
          .eigenvalues()(0);
  if (!(min_eigen >= min_spread * min_spread)) return Fit::kNotSpread;
  Eigen::Matrix3d a;
  a << s.xx, s.xy, s.x, s.xy, s.yy, s.y, s.x, s.y, n;
  const Eigen::Vector3d b(s.xz, s.yz, s.z);
  const Eigen::Vector3d theta = a.ldlt().solve(b);
  if (!theta.allFinite()) return Fit::kNotSpread;
  const double gradient = std::hypot(theta(0), theta(1));
  const double slope_deg = std::atan(gradient) * 180.0 / kPi;
  if (gate_surface && slope_deg > options.max_slope_deg) return Fit::kTooSteep;
  // Residual sum of squares from the sums: zz - theta . b (least squares).
  const double sse = std::max(0.0, s.zz - theta.dot(b));
  const double perpendicular_rms = std::sqrt(sse / n) / std::sqrt(1.0 + gradient * gradient);
  if (gate_surface && perpendicular_rms > options.max_plane_rms_m) return Fit::kNotPlanar;
  *height_m = s.z_ref + theta(2);
  return Fit::kAccepted;
}

struct LineHeight {
  std::uint64_t cell;
  int line_id;
  double height_m;
};

}  // namespace

void StripDifferenceOptions::Check() const {
  auto fail = [](const std::string& field, const std::string& problem) {
    throw Error("strip difference option " + field + " " + problem);
  };
  if (!(cell_size_m >= 0.05 && cell_size_m <= 1000.0))
    fail("cell_size_m", "must be 0.05 to 1000 m");
  if (min_points_per_line < 3) fail("min_points_per_line", "must be at least 3");
  if (!(max_plane_rms_m > 0.0 && std::isfinite(max_plane_rms_m))) {
    fail("max_plane_rms_m", "must be positive");
  }
  if (!(max_slope_deg >= 0.0 && max_slope_deg < 90.0)) fail("max_slope_deg", "must be 0 to 90");
}

StripDifferenceMap ComputeStripDifferenceMap(const std::vector<LineCloud>& clouds,
                                             const Rigid3d& body_from_lidar,
                                             const StripDifferenceOptions& options,
                                             ProgressSink* progress,
                                             const StripDifferenceMap* reference_cells,
                                             double time_offset_correction_s) {
  options.Check();
  StripDifferenceMap map;
  map.cell_size_m = options.cell_size_m;
  // With a reference: the (cell, line)s and (cell, pair)s to measure.
  std::map<int, std::unordered_set<std::uint64_t>> wanted_cells;  // per line id
  std::set<std::tuple<std::uint64_t, int, int>> wanted_pairs;
  if (reference_cells != nullptr) {
    if (reference_cells->cell_size_m != options.cell_size_m) {
      throw Error("the reference map's cells are " + std::to_string(reference_cells->cell_size_m) +
                  " m, not the " + std::to_string(options.cell_size_m) + " m asked for");
    }
    map.on_reference_cells = true;
    for (const CellDifference& c : reference_cells->cells) {
      const std::uint64_t key = CellKey(c.ix, c.iy);
      wanted_cells[c.line_a].insert(key);
      wanted_cells[c.line_b].insert(key);
      wanted_pairs.insert({key, c.line_a, c.line_b});
    }
  }
  const double s = options.cell_size_m;
  // Cells beyond +-2^30 cells from the origin are outside any flight (and the key's range).
  const double max_abs = s * 1073741824.0;
  std::size_t total_points = 0;
  for (const LineCloud& c : clouds) total_points += c.points.size();
  std::size_t done = 0;

  std::vector<LineHeight> heights;
  const std::unordered_set<std::uint64_t> no_cells;
  LineCloud scratch;
  for (const LineCloud& posed_cloud : clouds) {
    std::unordered_map<std::uint64_t, CellSums> cells;
    const auto wanted_it = wanted_cells.find(posed_cloud.line.id);
    const std::unordered_set<std::uint64_t>& wanted =
        wanted_it != wanted_cells.end() ? wanted_it->second : no_cells;
    if (reference_cells != nullptr && wanted.empty()) {
      done += posed_cloud.points.size();
      continue;
    }
    const LineCloud& cloud = qa_internal::PosedAt(posed_cloud, time_offset_correction_s, &scratch);
    const Eigen::Matrix3d r = body_from_lidar.rotation;
    const Eigen::Vector3d t = body_from_lidar.translation;
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      if ((i & 0xFFFF) == 0 && progress != nullptr) {
        if (progress->IsCancelRequested()) throw Cancelled();
        progress->Update("strip-difference map",
                         total_points ? double(done + i) / double(total_points) : 0.0);
      }
      const PosedPoint& p = cloud.points[i];
      const Eigen::Vector3d q = p.local_from_body_rotation.toRotationMatrix() *
                                    (r * p.point_in_lidar_m.cast<double>() + t) +
                                p.local_from_body_translation_m.vector();
      if (!q.allFinite() || std::abs(q.x()) > max_abs || std::abs(q.y()) > max_abs) continue;
      const int ix = static_cast<int>(std::floor(q.x() / s));
      const int iy = static_cast<int>(std::floor(q.y() / s));
      if (reference_cells != nullptr && wanted.count(CellKey(ix, iy)) == 0) continue;
      cells[CellKey(ix, iy)].Add(q.x() - (ix + 0.5) * s, q.y() - (iy + 0.5) * s, q.z());
    }
    done += cloud.points.size();
    for (const auto& [key, sums] : cells) {
      double height = 0.0;
      switch (FitCell(sums, options, reference_cells == nullptr, &height)) {
        case Fit::kAccepted:
          ++map.fits.accepted;
          heights.push_back({key, cloud.line.id, height});
          break;
        case Fit::kTooFew:
          ++map.fits.too_few_points;
          break;
        case Fit::kNotSpread:
          ++map.fits.not_spread;
          break;
        case Fit::kTooSteep:
          ++map.fits.too_steep;
          break;
        case Fit::kNotPlanar:
          ++map.fits.not_planar;
          break;
      }
    }
  }

  // Cells in (row, column) order, lines by id within a cell.
  std::sort(heights.begin(), heights.end(), [](const LineHeight& a, const LineHeight& b) {
    const int ay = CellY(a.cell), by = CellY(b.cell);
    if (ay != by) return ay < by;
    const int ax = CellX(a.cell), bx = CellX(b.cell);
    if (ax != bx) return ax < bx;
    return a.line_id < b.line_id;
  });
  for (std::size_t begin = 0; begin < heights.size();) {
    std::size_t end = begin + 1;
    while (end < heights.size() && heights[end].cell == heights[begin].cell) ++end;
    const std::size_t pairs_before = map.cells.size();
    for (std::size_t i = begin; i < end; ++i) {
      for (std::size_t j = i + 1; j < end; ++j) {
        // Two clouds of one line id (not expected) are no pair.
        if (heights[i].line_id == heights[j].line_id) continue;
        if (reference_cells != nullptr &&
            wanted_pairs.count({heights[i].cell, heights[i].line_id, heights[j].line_id}) == 0) {
          continue;
        }
        map.cells.push_back({CellX(heights[i].cell), CellY(heights[i].cell), heights[i].line_id,
                             heights[j].line_id, heights[j].height_m - heights[i].height_m});
      }
    }
    if (map.cells.size() > pairs_before) ++map.map_cells;
    begin = end;
  }

  // Per pair.
  std::vector<CellDifference> by_pair = map.cells;
  std::stable_sort(by_pair.begin(), by_pair.end(),
                   [](const CellDifference& a, const CellDifference& b) {
                     return a.line_a != b.line_a ? a.line_a < b.line_a : a.line_b < b.line_b;
                   });
  for (std::size_t begin = 0; begin < by_pair.size();) {
    std::size_t end = begin + 1;
    while (end < by_pair.size() && by_pair[end].line_a == by_pair[begin].line_a &&
           by_pair[end].line_b == by_pair[begin].line_b) {
      ++end;
    }
    LinePairDifference pair;
    pair.line_a = by_pair[begin].line_a;
    pair.line_b = by_pair[begin].line_b;
    pair.cells = end - begin;
    MeanAndRms(std::vector<CellDifference>(by_pair.begin() + begin, by_pair.begin() + end),
               &pair.mean_m, &pair.rms_m);
    map.pairs.push_back(pair);
    begin = end;
  }
  MeanAndRms(map.cells, &map.mean_m, &map.rms_m);
  if (progress != nullptr) progress->Update("strip-difference map", 1.0);
  return map;
}

void MeanAndRms(const std::vector<CellDifference>& cells, double* mean_m, double* rms_m) {
  if (cells.empty()) {
    *mean_m = *rms_m = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  double sum = 0.0, sum_sq = 0.0;
  for (const CellDifference& c : cells) {
    sum += c.dz_m;
    sum_sq += c.dz_m * c.dz_m;
  }
  *mean_m = sum / cells.size();
  *rms_m = std::sqrt(sum_sq / cells.size());
}

DifferenceHistogram HistogramOf(const std::vector<CellDifference>& cells, double half_range_m,
                                int bins) {
  DifferenceHistogram h;
  if (bins < 1 || !(half_range_m > 0.0) || !std::isfinite(half_range_m)) return h;
  h.first_edge_m = -half_range_m;
  h.bin_width_m = 2.0 * half_range_m / bins;
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  for (const CellDifference& c : cells) {
    if (!std::isfinite(c.dz_m)) continue;
    const double f = std::floor((c.dz_m - h.first_edge_m) / h.bin_width_m);
    const int bin = static_cast<int>(std::clamp(f, 0.0, static_cast<double>(bins - 1)));
    ++h.counts[static_cast<std::size_t>(bin)];
  }
  return h;
}

}  // namespace boresight

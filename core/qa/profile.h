#pragma once
// A profile: the points of every flight line in a thin vertical slice along a plan segment
// A -> B, as along-track distance and height, and how far apart the lines' surfaces are along
// it (a surveyor's section across a roof ridge or a facade, TerraScan/LP360 style).
//
// A point (local ENU) is in the slice when its plan position p satisfies
//   0 <= along = (p - A) . u <= |AB|   and   |across| = |(p - A) . n| <= width / 2
// with u = (B - A) / |AB| and n = u turned 90 deg to the left: a rectangle, boundaries
// included, no end caps. Heights are the local up coordinate.
//
// Surface distances: the slice is cut into bins of bin_m along AB (at most 100 000 bins: wider
// ones on longer sections); in every bin each line
// with at least min_points_per_bin points has the median height of them, and every pair of
// such lines (a < b by id) gives dz = median_b - median_a.

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <vector>

#include "core/geometry/pose.h"
#include "core/segmentation/line_cloud.h"
#include "core/util/progress.h"

namespace boresight {

struct ProfileSection {
  Eigen::Vector2d a_m = Eigen::Vector2d::Zero();  // start, local ENU (east, north), m
  Eigen::Vector2d b_m = Eigen::Vector2d::Zero();  // end, local ENU (east, north), m
  double width_m = 2.0;                           // full width of the slice, m

  double LengthM() const { return (b_m - a_m).norm(); }
  // Finite points at least 1 cm apart and a width in (0, 1000] m.
  bool Valid() const;
  bool operator==(const ProfileSection& o) const {
    return a_m == o.a_m && b_m == o.b_m && width_m == o.width_m;
  }
};

struct ProfileOptions {
  double bin_m = 1.0;               // along-track bin of the surface distances, m
  int min_points_per_bin = 3;       // points of one line a bin needs for its median
  std::size_t max_points = 400000;  // points kept for drawing (evenly thinned beyond), 0 = all

  void Check() const;  // throws Error naming the bad field
};

struct ProfilePoint {
  float along_m = 0.0f;   // from A along AB, m
  float across_m = 0.0f;  // left of AB positive, m
  float height_m = 0.0f;  // local up, m
  int line_id = 0;
};

struct ProfileBinDifference {
  double along_m = 0.0;  // bin centre from A, m
  int line_a = 0;        // line ids, line_a < line_b
  int line_b = 0;
  double dz_m = 0.0;  // median height of line b minus that of line a in the bin, m
};

struct ProfileLinePair {
  int line_a = 0;
  int line_b = 0;
  std::size_t bins = 0;
  double median_dz_m = std::numeric_limits<double>::quiet_NaN();  // over the pair's bins, m
};

struct Profile {
  ProfileSection section;
  std::size_t points_in_slice = 0;         // every point in the slice
  std::vector<ProfilePoint> points;        // for drawing: every k-th of them (options.max_points)
  std::vector<int> line_ids;               // the lines with points in the slice, ascending
  std::vector<ProfileBinDifference> bins;  // sorted by (along, line_a, line_b)
  std::vector<ProfileLinePair> pairs;      // sorted by (line_a, line_b)
};

// True when plan point `p` (local ENU east, north) is in the section's slice.
bool InSlice(const ProfileSection& section, const Eigen::Vector2d& p, double* along_m = nullptr,
             double* across_m = nullptr);

// The profile of `clouds` georeferenced with `body_from_lidar`, posed at
// `time_offset_correction_s` when it is finite (as ComputeStripDifferenceMap). Throws Error on
// an invalid section or options; polls `progress` for cancellation (throws Cancelled).
Profile ExtractProfile(const std::vector<LineCloud>& clouds, const Rigid3d& body_from_lidar,
                       const ProfileSection& section, const ProfileOptions& options,
                       ProgressSink* progress = nullptr,
                       double time_offset_correction_s = std::numeric_limits<double>::quiet_NaN());

}  // namespace boresight

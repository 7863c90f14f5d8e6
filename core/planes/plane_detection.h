#pragma once
// Plane detection in one georeferenced flight line with PCL sample consensus (thesis 4.4):
// planes are extracted one after another, each model drawn in the square cell with the most
// points left (local consensus; or from the whole line, as the thesis did) and its inliers
// taken from the whole line; the inliers of each model are split into spatially connected
// pieces (two parallel roofs at the same height are different planes), each piece is refitted
// by least squares. Deterministic: the random generator is seeded from the options. PCL stays
// inside the .cc file.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/util/progress.h"

namespace boresight {

enum class SacMethod { kRansac, kLmeds, kMsac, kRransac, kRmsac, kMlesac, kProsac };
const char* ToString(SacMethod method);  // "RANSAC", "LMEDS", ...
// Case-insensitive; throws Error listing the valid names.
SacMethod SacMethodFromString(const std::string& name);

// The sample consensus' probability of drawing at least one outlier-free sample (PCL
// setProbability): with max_iterations, when it stops early.
constexpr double kSacProbability = 0.99;

// With local consensus (PlaneDetectionOptions::consensus_cell_m > 0), a seed cell whose fits
// gave no plane this many times is not drawn from again.
constexpr int kCellMaxFailedFits = 3;

struct PlaneDetectionOptions {
  SacMethod method = SacMethod::kRansac;  // PCL sample consensus estimator
  double distance_threshold_m = 0.07;     // inlier distance to the model plane, m (thesis 7 cm)
  int max_iterations = 500;               // sample consensus iterations per extracted plane
  int min_points = 30;                    // smaller planes (after splitting) are dropped
  int max_planes = 40;                    // per line
  double voxel_size_m = 0.4;              // extra voxel downsampling before RANSAC, m; 0 = off
  double cluster_tolerance_m = 0.8;       // inliers closer than this are one connected piece, m
  double min_extent_m = 2.0;              // both in-plane extents must reach this, m
  double max_rms_m = 0.05;                // planes with larger refit RMS are dropped, m
  std::uint32_t seed = 12345;             // random seed of the sample consensus
  double stop_fraction = 0.02;            // stop when fewer points than this fraction remain
  // Whole-line consensus (consensus_cell_m = 0): stop after this many model fits in a row that
  // give no plane; bounds the work on a cloud without planes (e.g. one smeared by wrong
  // extrinsics), where every fit costs a full pass. (Local consensus bounds it per cell:
  // kCellMaxFailedFits.)
  int max_failed_attempts = 12;
  // Local consensus, m: each model is drawn in the square cell (of this side, in the local
  // horizontal plane) with the most remaining candidates, then its inliers are selected among
  // all of them. Small planes then fill most of the sample, so the estimator needs a few dozen
  // draws instead of max_iterations over the whole line. 0 = draw from the whole line (the
  // thesis's path: the largest plane first).
  double consensus_cell_m = 10.0;
  // Lines (or beam groups) detected at once by the pipeline; 0 = one per core, at most 4. The
  // planes do not depend on it (each line is detected alone, with its own seed).
  int threads = 0;

  void Check() const;
};

// A plane n . x = offset in the local frame, |n| = 1.
struct DetectedPlane {
  int line_id = 0;
  int plane_index = 0;  // 0, 1, ... in extraction order within the line
  Eigen::Vector3d normal_in_local = Eigen::Vector3d::UnitZ();
  double offset_m = 0.0;  // n . x for points on the plane, m
  Eigen::Vector3d centroid_in_local_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d min_in_local_m = Eigen::Vector3d::Zero();  // axis-aligned bounds
  Eigen::Vector3d max_in_local_m = Eigen::Vector3d::Zero();
  double extent_major_m = 0.0;  // in-plane extents along the principal axes, m
  double extent_minor_m = 0.0;
  double rms_m = 0.0;                        // RMS distance of its points to the plane, m
  std::vector<std::uint32_t> point_indices;  // into the line's cloud

  double SignedDistance(const Eigen::Vector3d& x) const {
    return normal_in_local.dot(x) - offset_m;
  }
};

struct PlaneDetectionResult {
  int line_id = 0;
  std::vector<DetectedPlane> planes;
  std::size_t input_points = 0;
  std::size_t points_in_planes = 0;
  std::string BriefReport() const;
};

// Detects planes in one line's georeferenced points. Throws Error on bad options, Cancelled
// when `progress` asks to stop.
PlaneDetectionResult DetectPlanes(const std::vector<Eigen::Vector3d>& points_in_local_m,
                                  int line_id, const PlaneDetectionOptions& options,
                                  ProgressSink* progress = nullptr);

// Least-squares plane through points (PCA): fills normal, offset, centroid, bounds, extents,
// rms. Needs >= 3 non-collinear points.
void FitPlane(const std::vector<Eigen::Vector3d>& points_in_local_m,
              const std::vector<std::uint32_t>& indices, DetectedPlane* plane);

}  // namespace boresight

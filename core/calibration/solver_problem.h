#pragma once
// One solve of the bundle adjustment (internal to the calibration layer): the Ceres problem of
// the extrinsics, the time offset, the trajectory correction knots and the planes, solved from
// the given start, then its covariance (solver_covariance.h) and observability
// (solver_uncertainty.cc). The outlier passes around it are SolveExtrinsics'
// (extrinsics_solver.h).

#include <array>
#include <functional>
#include <vector>

#include "core/calibration/extrinsics_solver.h"
#include "core/calibration/solver_covariance.h"
#include "core/calibration/trajectory_knots.h"

namespace boresight::detail {

constexpr double kDegPerRad = 180.0 / kPi;
inline bool IsAngle(int i) { return i < 3; }
inline bool IsTime(int i) { return i == kTimeOffsetIndex; }
// Solver units (rad, m, s) per reported unit (deg, m, s).
inline double ToSolverUnits(int i) { return IsAngle(i) ? 1.0 / kDegPerRad : 1.0; }
inline const char* UnitOf(int i) { return IsAngle(i) ? " deg" : IsTime(i) ? " s" : " m"; }

// Two unit vectors completing the unit normal n to an orthonormal basis (the planes' tangent
// space in the solver and the information floor).
void TangentBasis(const Eigen::Vector3d& n, Eigen::Vector3d* b1, Eigen::Vector3d* b2);

// The indices 0 .. n-1 ordered by (major[i], minor[i]), ties in index order: what a stable
// sort by that pair gives, in two counting passes (O(n + counts)). Keys in [0, count).
std::vector<std::size_t> OrderByKeys(const std::vector<int>& major, int major_count,
                                     const std::vector<int>& minor, int minor_count);

// Each point's share of a lone point's weight for the INS record noise it shares with the
// other points of its plane group and line in one record's time (RecordNoise): one per point,
// all 1 when `noise` is off. `planes` are the groups' planes (local frame), `body_from_lidar`
// the extrinsics the points are georeferenced with (record_noise_weights.cc).
std::vector<double> RecordNoiseWeights(const std::vector<SolverPoint>& points,
                                       const std::vector<Eigen::Vector4d>& planes,
                                       const Extrinsics& extrinsics, const RecordNoise& noise);

// Each point's weight in the solve: its own (SolverPoint::weight, checked finite and > 0),
// times its RecordNoiseWeights share with options.record_noise_weighting.
std::vector<double> PointWeights(const std::vector<SolverPoint>& points,
                                 const std::vector<Eigen::Vector4d>& planes,
                                 const Extrinsics& extrinsics, const SolverOptions& options);

// Whether a solve's result is the one returned (its covariance is wanted), asked once Ceres
// has finished: the estimate, time offset, planes, costs and residuals are set.
using IsFinalSolve = std::function<bool(const SolverResult&)>;

// One Ceres solve and, unless `is_final` says the result is not the one returned, its
// covariance, observability and usable verdict (a result without them, usable false, must
// not leave the solver).
SolverResult SolveOnce(const std::vector<SolverPoint>& points,
                       const std::vector<Eigen::Vector4d>& initial_planes,
                       const Extrinsics& initial, double initial_time_offset_s,
                       const SolverOptions& options, const SolverIterationCallback& callback,
                       const IsFinalSolve& is_final = nullptr);

// The last step of SolveOnce (solver_uncertainty.cc): from the covariance pass's result, the
// solve's sigma0, the solver parameters' covariance (with the share of the INS attitude error
// the attitude correction does not estimate; infinite for parameters without information) and
// correlations, the knots' 1 sigma and the correction per line, and the observability (the
// parameters' information with the knots marginalised). `positions`: each point's place
// between the knots; `knot_values` (knots.count() of them, m) and `attitude_values` (as many,
// rad; null without the attitude correction): the solved correction.
void SetUncertainty(const CovarianceAccumulator::Result& cov,
                    const std::vector<SolverPoint>& points,
                    const std::vector<TrajectoryKnots::Position>& positions,
                    const TrajectoryKnots& knots, const Eigen::Vector3d* knot_values,
                    const Eigen::Vector3d* attitude_values,
                    const std::array<bool, kSolverParameterCount>& fixed,
                    const SolverOptions& options, SolverResult* result);

}  // namespace boresight::detail

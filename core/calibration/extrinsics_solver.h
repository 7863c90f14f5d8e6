#pragma once
// Joint least squares of the extrinsics, the LiDAR time offset and the associated planes (a
// small bundle adjustment):
//   minimise  sum_i rho( (n_g . p_local_i - d_g)^2 )  [+ priors]
//   p_local_i = local_from_body(t_i + dt) * (body_from_lidar(roll..z) * p_lidar_i)
// with local_from_body(t_i + dt) to first order in dt from the point's pose and the body's
// motion at t_i (velocity, angular rate): dt = time_offset - the offset the point was posed at.
// Unknowns: the six extrinsics (deg, m), the time offset correction (s; any of the seven can
// be held fixed) and, per plane group g, a unit normal n_g (ceres::SphereManifold<3>) and an
// offset d_g. Ceres Levenberg-Marquardt with the plane blocks eliminated by the Schur
// complement. Then up to three more solves, each
// from the last one's result, leave out points far from their plane (outlier_rejection_sigma):
// pieces of another surface in a group, edges; the reported iterations run on across them.
//
// INS trajectory errors (SolverOptions::trajectory_*): the INS position is corrected by a
// smooth function of time, c(t), linear between knots every trajectory_knot_spacing_s over
// the points' time span, with a first-order Gauss-Markov prior (sigma per axis, correlation
// time): c(t_0) ~ N(0, s^2), c(t_k) - phi c(t_k-1) ~ N(0, s^2 (1 - phi^2)), phi =
// exp(-spacing / tau). A slowly wandering INS error is then read as what it is instead of as
// boresight; a constant shift per line, which is what a lever arm does on one line, is only
// allowed as far as the prior allows, and the extrinsics' covariance includes what the
// correction leaves uncertain (the knots are marginalised like the planes).
//
// Uncertainty (solver_covariance.h; the covariance options of SolverOptions): the normal
// matrix of the extrinsics with the planes marginalised (Schur complement) gives the formal
// covariance, scaled by the a-posteriori residual variance. Points of one plane in one line are not
// independent (INS errors move them together), and a plane seen in few lines absorbs part of its
// lines' errors, so each parameter's variance is the largest of the formal one, a cluster-robust
// (sandwich) one with one cluster per (plane group, line) and per line segment of
// `cluster_duration_s`, and a delete-one-(plane group, line) jackknife (`jackknife`, with enough
// blocks).

#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/geometry/pose.h"
#include "core/util/progress.h"

namespace boresight {

// The solver's parameters, in this order: roll, pitch, yaw (deg), lever arm x, y, z (m),
// LiDAR time offset correction (s). Covariances and verdicts use these units.
constexpr int kSolverParameterCount = 7;
constexpr int kTimeOffsetIndex = 6;
using ParameterVector = Eigen::Matrix<double, kSolverParameterCount, 1>;
using ParameterMatrix = Eigen::Matrix<double, kSolverParameterCount, kSolverParameterCount>;
const char* SolverParameterName(int i);  // Extrinsics::ParameterName, then "time_offset_s"

enum class RobustLoss { kNone, kHuber, kCauchy };
const char* ToString(RobustLoss loss);                     // "none", "huber", "cauchy"
RobustLoss RobustLossFromString(const std::string& name);  // case-insensitive; throws Error

// One point of an associated plane, ready for the solver.
struct SolverPoint {
  Eigen::Vector3d point_in_lidar_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d local_from_body_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d local_from_body_translation_m = Eigen::Vector3d::Zero();
  // The body's motion at the point's time (Trajectory::MotionAt): local frame velocity, m/s,
  // and body frame angular rate, rad/s. Zero: the time offset has no effect on this point.
  Eigen::Vector3d velocity_local_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_rate_body_radps = Eigen::Vector3d::Zero();
  double posed_time_offset_s = 0.0;  // time offset correction the pose above was taken at, s
  int group = 0;                     // plane group index, 0 .. group_count-1
  int line_id = 0;                   // flight line
  double time_s = 0.0;               // time within the flight (any origin), s; for clustering
  // The point's weight against a lone point's; SolveOnce multiplies it by the share of the
  // INS record noise it shares with the plane's other points (SolverOptions::record_noise).
  double weight = 1.0;
};

// The INS's white noise per trajectory record (the information floor's, FloorNoise), which
// every point posed from that record shares: the points of one plane group and line within
// one record's time carry the same error along the plane's normal, so with m of them each
// counts (r^2 + s^2) / (r^2 + m s^2) of a lone point (r: the point's own noise, s: the
// record's error along the normal at the point), and together they count as one observation
// of their mean, as the generalised least squares would weigh them. A record spacing of 0
// turns it off.
struct RecordNoise {
  double record_spacing_s = 0.0;  // the trajectory's record spacing, s; 0 = off
  double range_sigma_m = 0.015;   // a point's own noise along the normal, m
  double horizontal_m = 0.02;     // per record, local east and north, m
  double vertical_m = 0.03;       // per record, local up, m
  double roll_pitch_deg = 0.005;  // per record, about the local level axes, deg
  double heading_deg = 0.01;      // per record, about the local vertical, deg
  bool on() const { return record_spacing_s > 0; }
};

// A prior value +- sigma on one lever-arm component.
struct LeverArmPrior {
  bool enabled = false;
  double value_m = 0.0;   // m, body frame
  double sigma_m = 0.01;  // 1 sigma, m
};

// Solves after the first that leave out outliers (SolverOptions::outlier_rejection_sigma), at
// most.
constexpr int kMaxOutlierPasses = 3;

struct SolverOptions {
  RobustLoss loss = RobustLoss::kHuber;  // robust loss on point-to-plane residuals
  double loss_scale_m = 0.05;            // where the robust loss starts to bend, m
  std::array<bool, 6> fixed = {false, false, false, false, false, false};  // roll..z held fixed
  std::array<LeverArmPrior, 3> lever_arm_prior;                            // x, y, z
  // The LiDAR time offset correction dt (s; LiDAR time + manifest offset + dt = trajectory
  // time). Estimated unless fixed (or no point moves with it); a prior like the lever arm's
  // (value_m and sigma_m in seconds here); `time_offset_range_s` bounds the search: a larger
  // estimate is a gross timing error, not a latency (the pipeline stops with an error).
  bool fix_time_offset = false;
  LeverArmPrior time_offset_prior;
  double time_offset_range_s = 0.05;       // s
  double max_sigma_time_offset_s = 0.002;  // larger 1 sigma: "not determined", s
  // The trajectory correction (see the top of this file). Sigma and correlation time: a
  // post-processed GNSS/INS (a few centimetres, wandering over a minute). Off here, on in
  // PipelineOptions (a real flight's trajectory wanders); a flight manifest that states its
  // trajectory's slow error (trajectory.position_error_*) sets these, and an error of 0 (a
  // simulation's ideal INS) turns the correction off.
  bool trajectory_correction = false;
  double trajectory_sigma_m = 0.03;             // per axis, 1 sigma, m
  double trajectory_correlation_time_s = 60.0;  // s
  double trajectory_knot_spacing_s = 5.0;       // s (a twelfth of the correlation time above)
  // With the trajectory correction, the INS attitude as well: a small rotation of the body
  // about its origin (body frame, as an INS states its roll and pitch errors), linear between
  // the same knots, with the same Gauss-Markov prior from ins_sigma_roll_pitch_deg (about the
  // body's x and y) and, with attitude_correction_heading, ins_sigma_heading_deg (about its z,
  // not the local vertical: about the vertical, its flight mean would no longer be exactly a
  // boresight yaw, and on `realistic` seeds 1, 4, 5 the yaw's 1 sigma doubled, its errors
  // -0.040 / -0.002 / +0.017 deg; again with knots 5 s apart, seeds 1-15: the yaw's floor
  // 0.0065 -> 0.0053 deg, but its error rms 0.0048 -> 0.0065 deg). The part common to the whole
  // flight turns the LiDAR as a boresight error does, so the prior alone separates them: those
  // angles' covariance then carries that error (instead of InsAttitudeErrorShare, which is used for
  // the axes not corrected), and an attitude wander that differs from line to line is not read as
  // boresight, lever arm or time offset. Without the heading the yaw keeps the heading's share
  // (InsAttitudeErrorShare); with it, a heading wander in the turns, where a heading error looks
  // like the time offset times the turn rate, is not read as a time offset. Both off here, on in
  // PipelineOptions. Measured on `realistic` seeds 1-5: roll and pitch alone, the largest angle
  // error 0.0188 -> 0.0066 deg but seed 4's time offset 3.6 sigma off (+0.26 ms); with the heading,
  // every error within 2.5 sigma (time offset within 0.15 ms, the yaw's 1 sigma at the information
  // floor) and the largest angle error 0.0166 deg (yaw, 2.5 sigma).
  bool attitude_correction = false;
  bool attitude_correction_heading = false;
  // Weigh the points that share an INS record as one observation (RecordNoise). Off here;
  // on in PipelineOptions, which takes the noise from its information floor's and the
  // spacing from the trajectory (record_noise, below).
  bool record_noise_weighting = false;
  RecordNoise record_noise;
  int max_iterations = 50;             // Levenberg-Marquardt iterations
  double function_tolerance = 1e-10;   // relative cost change to stop
  double parameter_tolerance = 1e-10;  // relative step to stop
  // ... or when two successive steps move no angle more than this, no lever-arm component
  // more than this and the time offset less than this: the planes (nuisance) can crawl on
  // for dozens of iterations after the calibration parameters have settled (measured on
  // `recommended`, seed 1: the first round's angles moved < 2e-5 deg in its last 40 of 50).
  double extrinsics_step_tolerance_deg = 1e-5;  // deg
  double extrinsics_step_tolerance_m = 1e-5;    // m
  double extrinsics_step_tolerance_s = 1e-7;    // s
  // Threads that evaluate the points' residuals and Jacobians (ParallelPointsEvaluation; 0 = one
  // per core, at most 4); Ceres itself runs on one: the same bits for any count.
  int num_threads = 0;
  // Point-to-plane Jacobians written out (true) or by Ceres' automatic differentiation (false:
  // the reference they are tested and benchmarked against; 3-4x slower).
  bool analytic_derivatives = true;
  // Points with the same plane and knots share a residual block of up to this many rows, each
  // robust on its own (RobustPointsCost); 1 gives each point its own block with Ceres' loss
  // (the path before: the same minimum, 2-3x slower). 256 rather than 64 since the blocks are
  // compressed (the solve stage on `realistic` seed 1: 5.6 -> 4.5 s; 1024 gained nothing).
  int points_per_residual_block = 256;
  // A shared block with more rows than parameters hands Ceres its compression instead (the
  // same cost, gradient and Gauss-Newton model to rounding; RobustPointsCost): Ceres' Schur
  // elimination, on one thread, reads fewer rows.
  bool compress_residual_blocks = true;
  double cluster_duration_s = 2.0;  // covariance clusters split a line this often, s
  bool jackknife = true;            // covariance also from leaving out one line of a plane
  // ... when there are at least this many (plane group, line) blocks: with fewer (the thesis
  // flight has 3 planes in 2 lines) leaving one out removes a large share of the data and the
  // jackknife is far too cautious.
  int jackknife_min_blocks = 20;
  // Covariance also from leaving out one whole line (or turn) at a time: an INS error is
  // shared by every plane a line sees, which a (plane group, line) block does not leave out.
  // Used with at least jackknife_min_lines lines and turns.
  bool jackknife_lines = true;
  int jackknife_min_lines = 6;
  double max_sigma_angle_deg = 0.02;  // larger 1 sigma: angle "not determined", deg
  // larger 1 sigma: lever arm "not determined" (no better than a careful tape measure), m
  double max_sigma_lever_m = 0.015;
  double max_correlation = 0.98;  // |correlation| above which the pair is weak
  double point_sigma_m = 0.02;    // expected point noise; weights the priors, m
  // After a first solve, points farther from their plane than this many robust sigmas
  // (1.4826 x median |residual|), and than outlier_floor_m, are dropped and the solve is
  // repeated from its result (pieces of other surfaces in a group, edges); 0 = off.
  double outlier_rejection_sigma = 4.0;
  double outlier_floor_m = 0.03;  // never drop points closer to their plane than this, m
  // A weak prior on every free parameter at its initial value keeps directions the data do
  // not determine from wandering (negligible where the data determine them); 0 = off.
  double stabilizing_sigma_deg = 5.0;  // deg
  double stabilizing_sigma_m = 0.2;    // m (about a tape measure's accuracy)
  // Where the stabilizing priors sit; unset: at the solve's initial value. The pipeline sets
  // the flight's initial extrinsics so that outer rounds do not move it.
  bool has_stabilizing_center = false;
  Extrinsics stabilizing_center;
  // INS attitude accuracy. Its error is common to all points of a line, so it does not average
  // away with points: sigma_angle^2 += ins_sigma^2 x InsAttitudeErrorShare (roll, pitch:
  // roll/pitch sigma; yaw: heading sigma): 1 / lines for an error independent from line to
  // line; with trajectory_correction, the slow error's share that the flight's mean keeps.
  // 0 = off.
  double ins_sigma_roll_pitch_deg = 0.005;  // deg, 1 sigma
  double ins_sigma_heading_deg = 0.01;      // deg, 1 sigma

  void Check() const;
  // fixed, then fix_time_offset: per solver parameter.
  std::array<bool, kSolverParameterCount> AllFixed() const;
};

// Per solver iteration (what a live convergence chart needs).
struct SolverIteration {
  int iteration = 0;
  double cost = 0.0;  // 0.5 * sum of squared (robustified) residuals, m^2
  double cost_change = 0.0;
  double gradient_norm = 0.0;
  double step_norm = 0.0;
  bool step_successful = false;
  Extrinsics estimate;         // the parameters after this iteration
  double time_offset_s = 0.0;  // the time offset correction after this iteration, s
};

// Called from the solver's thread after every iteration. Return false to stop the solve
// (it ends with the current estimate, reported as cancelled).
using SolverIterationCallback = std::function<bool(const SolverIteration&)>;

struct ParameterVerdict {
  bool determined = true;
  double sigma = 0.0;               // 1 sigma, deg or m (infinity when not determined at all)
  double variance_inflation = 1.0;  // sigma(all free) / sigma(others known)
  // Formal sigma with the trajectory correction free / with the INS trajectory taken as exact
  // (1 without the correction): what the INS wander the solver allows for costs.
  double trajectory_inflation = 1.0;
  int most_correlated_with = -1;  // parameter index (roll..z), or -1
  double correlation = 0.0;       // with that parameter
  std::string advice;             // a sentence for the surveyor, empty when determined
  // A sentence when trajectory_inflation >= kTrajectoryLimitedInflation (else empty): the INS
  // trajectory, more than the flight's geometry, limits this parameter.
  std::string trajectory_note;
};

// From this trajectory_inflation on, a parameter's verdict says the INS trajectory limits it.
constexpr double kTrajectoryLimitedInflation = 2.0;

struct ObservabilityReport {
  std::array<ParameterVerdict, kSolverParameterCount> parameters;  // roll .. z, time offset
  ParameterVector normal_eigenvalues = ParameterVector::Zero();
  ParameterMatrix normal_eigenvectors = ParameterMatrix::Zero();
  double condition_number = 0.0;  // of the scaled normal matrix of the free parameters
  // One line per undetermined parameter (or "all determined"), then each trajectory_note and
  // what narrows them.
  std::string Summary() const;
};

struct ResidualStatistics {
  std::size_t count = 0;
  double rms_m = 0.0;
  double q0_m = 0, q1_m = 0, median_m = 0, q3_m = 0, q4_m = 0;  // |residual| quartiles
  static ResidualStatistics Of(std::vector<double> residuals_m);
};

// The estimated INS position correction c(t) (local frame, m): at its knots, and its summary
// over each flight line.
struct TrajectoryCorrection {
  std::vector<double> knot_times_s;             // the points' time base (SolverPoint::time_s)
  std::vector<Eigen::Vector3d> knot_offsets_m;  // c at each knot, m
  std::vector<double> knot_sigma_m;             // largest per-axis 1 sigma at each knot, m
  // The attitude correction at each knot (SolverOptions::attitude_correction; empty without):
  // a small rotation of the body about its origin, body frame (x, y, z), deg.
  std::vector<Eigen::Vector3d> knot_attitude_deg;
  struct Line {
    int line_id = 0;
    Eigen::Vector3d mean_m = Eigen::Vector3d::Zero();  // mean of c over the line's points, m
    double max_m = 0.0;                                // largest |c| at the line's points, m
    double sigma_m = 0.0;                              // largest knot 1 sigma within the line, m
    Eigen::Vector3d mean_attitude_deg = Eigen::Vector3d::Zero();  // mean attitude correction, deg
  };
  std::vector<Line> lines;
  bool empty() const { return knot_times_s.empty(); }
};

// The share of an INS attitude error's variance that stays in the boresight angles: the
// variance of its mean over the points, which turns the body frame, and with it the LiDAR, as
// a boresight error would. At least 1 / lines (independent per line); for an error that wanders
// as a first-order Gauss-Markov process with correlation time tau_s (> 0) over a flight of
// duration_s, the variance of its time average,
//   (2 tau / T) (1 - (tau / T) (1 - exp(-T / tau))),
// which is near 1 while T << tau (nothing averages away) and near 2 tau / T for long flights.
double InsAttitudeErrorShare(std::size_t lines, double duration_s, double tau_s);

struct SolverResult {
  bool converged = false;  // Ceres reported convergence
  bool cancelled = false;
  bool usable = false;  // a valid estimate with finite covariance for free parameters
  std::string message;  // Ceres' brief report, or why it is not usable
  Extrinsics initial;
  Extrinsics estimate;
  double initial_time_offset_s = 0.0;   // time offset correction, s
  double time_offset_s = 0.0;           // estimated correction, s
  bool time_offset_estimated = false;   // free, and some point moves with it
  std::vector<Eigen::Vector4d> planes;  // per group: normal (x, y, z), offset
  TrajectoryCorrection trajectory;      // empty when off
  std::vector<SolverIteration> iterations;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double sigma0_m = 0.0;        // a-posteriori residual standard deviation, m
  std::size_t point_count = 0;  // points in the (last) solve
  std::size_t group_count = 0;
  std::size_t outliers_rejected = 0;    // points left out of the last solve
  double outlier_limit_m = 0.0;         // |residual| above which they were left out, m
  ResidualStatistics residuals_before;  // plain point-to-plane distances at the start
  ResidualStatistics residuals_after;
  ParameterMatrix covariance = ParameterMatrix::Zero();  // deg, m, s
  ParameterMatrix correlation = ParameterMatrix::Identity();
  ObservabilityReport observability;

  std::array<double, kSolverParameterCount> Sigma() const;  // sqrt of the covariance diagonal
  bool IsSolutionUsable() const { return usable; }
  std::string BriefReport() const;
};

// Signed distance of a point to a plane (normal, offset; local frame) with `body_from_lidar`
// and the time offset correction `time_offset_s` (first order from the point's motion), m.
double PointToPlaneDistance(const SolverPoint& point, const Rigid3d& body_from_lidar,
                            const Eigen::Vector4d& plane, double time_offset_s);

// The time offset correction that puts the most points on their planes, searched on a grid
// of `step_s` over [centre_s - range_s, centre_s + range_s] and refined by a parabola through
// the best grid point and its neighbours: minimises sum_i min(r_i(dt)^2, gate_m^2) with r_i
// the first-order distance of PointToPlaneDistance. Unlike the solve, points far from their
// plane at the start still count once the offset brings them onto it, so the result does not
// lean towards the offset the points were matched at. A start for the solve, not an estimate.
struct TimeOffsetScan {
  double time_offset_s = 0.0;        // the best correction, s
  std::size_t points_on_plane = 0;   // points within gate_m at it
  std::size_t points_at_centre = 0;  // ... at centre_s
  double cost = 0.0;                 // the truncated cost at it, m^2
  double cost_at_centre = 0.0;       // ... at centre_s, m^2
};
TimeOffsetScan ScanTimeOffset(const std::vector<SolverPoint>& points,
                              const std::vector<Eigen::Vector4d>& planes,
                              const Extrinsics& extrinsics, double centre_s, double range_s,
                              double step_s, double gate_m);

// Initial plane parameters per group (normal, offset); `points` hold the group of each point.
// `initial_time_offset_s`: the correction to start from (s).
// Throws Error on inconsistent input or bad options; Cancelled is never thrown (see callback).
SolverResult SolveExtrinsics(const std::vector<SolverPoint>& points,
                             const std::vector<Eigen::Vector4d>& initial_planes,
                             const Extrinsics& initial, const SolverOptions& options,
                             const SolverIterationCallback& callback = nullptr,
                             double initial_time_offset_s = 0.0);

// Verdict per parameter from the Schur-complement normal matrix (free parameters only;
// deg, m and s; the trajectory correction's knots marginalised) and the covariance. With
// `normal_exact_trajectory` (the same matrix with the knots held instead), each verdict's
// trajectory_inflation compares the two. Exposed for tests.
ObservabilityReport AnalyzeObservability(const ParameterMatrix& normal,
                                         const ParameterMatrix& covariance,
                                         const std::array<bool, kSolverParameterCount>& fixed,
                                         const SolverOptions& options,
                                         const ParameterMatrix* normal_exact_trajectory = nullptr);

}  // namespace boresight

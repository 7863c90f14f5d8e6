#pragma once
// The calibration engine: from a loaded flight to calibrated extrinsics with honest
// uncertainty. Each stage is a plain function with an options struct (units, Check()) and a
// result struct, so the desktop app can run, inspect and redo stages one by one; RunCalibration
// runs them all on a loaded flight (the desktop app), CalibrateFlightFile on a flight's files,
// streaming the LiDAR so that memory does not grow with the recording (the CLI).
//
//   LoadFlight (core/flight)                       -> Flight
//   SegmentFlight            steady lines          -> SegmentationResult
//   BuildLineClouds          posed, voxel-thinned  -> std::vector<LineCloud>
//   GeoreferenceLine[ForDisplay] (core/segmentation/line_cloud.h): fast, for a slider
//   DetectPlanesInLines      PCL sample consensus  -> std::vector<PlaneDetectionResult>
//   DetectPlanesInBeamGroups the same per (line, beam group) of a BeamSplit (first rounds)
//   DetectRoundPlanes        one outer round's planes, detected and associated
//   AssociatePlanes (core/planes/plane_association.h), manual decisions take precedence
//   SolveCalibration         Ceres bundle adjustment of extrinsics + planes -> SolverResult
//   RunCalibration           all of it, outer iterations of georeference/detect/associate/solve
//   CalibrateFlightFile      the same from the manifest: trajectory, lines, one LiDAR pass
//   Export: core/pipeline/calibration_io.h
//
// Threading: every function here is reentrant; nothing keeps references to its arguments
// after it returns. Observers are called from the thread running the stage.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/calibration/extrinsics_solver.h"
#include "core/calibration/information_floor.h"
#include "core/flight/flight.h"
#include "core/geometry/pose.h"
#include "core/planes/plane_association.h"
#include "core/planes/plane_detection.h"
#include "core/segmentation/flight_lines.h"
#include "core/segmentation/line_cloud.h"
#include "core/util/progress.h"

namespace boresight {

// Which points of the associated planes feed the solver.
struct SamplingOptions {
  int max_points_per_plane = 400;  // per detected plane (one line), evenly spread; 0 = all
  // The first round's cap instead (it solves the angles alone, from planes found with wide
  // thresholds, to within the later rounds' reach: a quarter of the points cost a quarter of
  // the time and move its angles by about their 1 sigma); 0 = max_points_per_plane.
  int first_round_max_points_per_plane = 100;
  double min_point_spacing_m = 0.0;  // extra voxel grid on a plane's points, m; 0 = off
  // Points of the turns between lines (at most turn_max_duration_s long) that lie on the
  // planes found in the lines (within turn_max_distance_m of a group's plane, inside its
  // points' bounding box + kTurnPointBoxMarginM; 0: planes.distance_threshold_m), up to
  // max_points_per_plane per (plane group, turn), join the solve once a round moved no angle by
  // more than kSettledMaxAngleChangeDeg (as the time offset does: the planes are then where the
  // turns' points are). Banking and turning, they carry most of what separates the time offset and
  // lever arm z from x.
  bool turn_points = true;
  double turn_max_duration_s = 30.0;  // s
  double turn_max_distance_m = 0.0;   // m

  void Check() const;
};

struct PipelineOptions {
  // Real trajectories wander: their position and attitude.
  PipelineOptions() {
    solver.trajectory_correction = solver.attitude_correction = true;
    solver.attitude_correction_heading = true;
    solver.record_noise_weighting = true;
  }
  SegmentationOptions segmentation;
  LineCloudOptions line_cloud;
  PlaneDetectionOptions planes;
  AssociationOptions association;
  SamplingOptions sampling;
  SolverOptions solver;
  // The noise the information floor assumes (InformationFloor); `information_floor` = false
  // skips it.
  bool information_floor = true;
  FloorNoise floor_noise;
  bool split_test = true;             // the repeatability check after the last round (SplitTest)
  int max_outer_iterations = 8;       // georeference -> detect -> associate -> solve rounds
  double outer_tolerance_deg = 2e-4;  // stop when no angle changed more than this, deg
  double outer_tolerance_m = 2e-4;    // ... and no lever-arm component more than this, m
  // ... or (from the second round on, with residuals below kConvergedMaxResidualFactor x the
  // detection threshold) no parameter changed more than this multiple of its 1-sigma:
  // re-detecting planes moves the solution by about its 1-sigma each round, so more rounds
  // only add time and a random walk. 0 = off.
  double outer_tolerance_sigma = 1.5;
  // First round only: association thresholds are multiplied by this, since planes seen with
  // wrong initial extrinsics disagree more (up to ~2x the error on opposite lines).
  double initial_association_factor = 4.0;
  // From the third round on (the first two detect with other thresholds or extrinsics degrees
  // off), the last round's planes keep their points and are only refitted when, at the round's
  // estimate, every plane's points fit it within this of the RMS they had, m: a small change of
  // the extrinsics moves a line's points almost rigidly, and a detection would find the same
  // points. 0 = detect every round.
  double refit_max_rms_growth_m = 0.002;
  // First round only: the plane detection's distance threshold and max RMS are multiplied by
  // this, since wrong extrinsics on a pitched platform warp large planes by decimetres.
  double initial_detection_factor = 4.0;
  // Planes are detected per (line, beam group): the points of each line are split into this
  // many groups of adjacent beam elevations (laser_id), so that a boresight error, which
  // displaces what forward- and backward-looking beams see, does not blur one line's planes.
  // Planes are then associated across groups and lines. 1 = whole lines. Not applied when
  // manual associations are given (they name planes of whole lines).
  int beam_groups = 4;
  int beam_group_rounds = 1;  // rounds (from the first) that split by beam; 0 = all rounds
  // Rounds that split by beam: a plane group must hold planes of
  // association.min_lines_per_group distinct flight lines ("a plane seen in one line is
  // dropped"; beam groups of one flight line may still be linked). false = sub-clouds count
  // as lines, so beam groups of a single flight line can make a group.
  bool split_groups_count_flight_lines = true;
  // The manifest's trajectory.position_error_sigma_m and position_error_correlation_time_s,
  // where it states them, replace solver.trajectory_sigma_m and
  // solver.trajectory_correlation_time_s (and an error of 0 turns the correction off). false
  // keeps these options' values. SetPipelineOverrides turns it off for a targeted override of
  // either.
  bool trajectory_prior_from_manifest = true;

  void Check() const;
};

// --- options <-> text ----------------------------------------------------------------------
// Keys are "<section>.<field>", e.g. "planes.distance_threshold_m", "solver.loss",
// "solver.fixed.z_m", "solver.prior.z_m.sigma_m", "max_outer_iterations".
std::vector<std::string> PipelineOptionKeys();
// Throws Error naming the key (unknown key, or a value that does not parse).
void SetPipelineOption(PipelineOptions* options, const std::string& key, const std::string& value);
std::string GetPipelineOption(const PipelineOptions& options, const std::string& key);
// key=value overrides given one by one (the CLI's --set): SetPipelineOption in order, and an
// override of solver.trajectory_sigma_m or solver.trajectory_correlation_time_s also sets
// trajectory_prior_from_manifest = false, unless the overrides set that key themselves, so
// that the value asked for is the one used.
void SetPipelineOverrides(PipelineOptions* options,
                          const std::vector<std::pair<std::string, std::string>>& key_values);
// Nested YAML mapping: sections as mappings, fields as scalars. `with_descriptions`: each key
// preceded by a comment with its description, unit and default (PipelineOptionDocs); the text
// reads back the same with PipelineOptionsFromYaml.
std::string PipelineOptionsToYaml(const PipelineOptions& options, bool with_descriptions = false);
// Unknown keys throw Error; missing keys keep their defaults. `source` names the origin in
// error messages.
PipelineOptions PipelineOptionsFromYaml(const std::string& yaml_text,
                                        const std::string& source = "options");

// --- documentation of the options and of the fixed thresholds (option_docs.cc) ------------
// The one place an option key is explained: `boresight options`, `calibrate --print-options`,
// the desktop app's tooltips and docs/options.md read it.
struct PipelineOptionDoc {
  std::string key;            // as PipelineOptionKeys(), or a fixed threshold's name
  std::string unit;           // "m", "deg", "s", "count", "bool", "text", "factor", ...
  std::string description;    // what it does, when to change it, the trade-off
  std::string default_value;  // options: read from a default PipelineOptions; fixed: its value
  std::string where;          // fixed thresholds: the source file that uses it; options: empty
};
// One per PipelineOptionKeys() key, in that order.
std::vector<PipelineOptionDoc> PipelineOptionDocs();
// The documentation of one key; throws Error for an unknown key.
PipelineOptionDoc PipelineOptionDocOf(const std::string& key);
// The keys the table has text for, sorted (a test checks they are PipelineOptionKeys()).
std::vector<std::string> DocumentedPipelineOptionKeys();
// The numbers that change results but are not options (named constants, below and in the
// stages' headers), with where they are used.
std::vector<PipelineOptionDoc> FixedThresholdDocs();
// docs/options.md: both tables in Markdown (key | unit | default | description).
std::string PipelineOptionsMarkdown();

// --- fixed thresholds (not options; FixedThresholdDocs explains them) ----------------------
// The previous round's largest angle change up to which the time offset, the trajectory
// correction and the turns' points join, deg.
constexpr double kSettledMaxAngleChangeDeg = 0.05;
// The time offset scan before a round's solve (ScanTimeOffset): its grid step, s; how much
// more loosely than the solve it matches the turns' points to the planes (factor, floor m);
// and how much lower its cost must be than at the current offset for the solve to start there.
constexpr double kTimeOffsetScanStepS = 5e-4;
constexpr double kTimeOffsetScanGateFactor = 4.0;
constexpr double kTimeOffsetScanGateMinM = 0.3;
constexpr double kTimeOffsetScanMinCostRatio = 0.99;
// Time offset change below which the rounds have converged (with the angle and lever limits), s.
constexpr double kOuterToleranceTimeS = 2e-5;
// Residual rms, as a multiple of planes.distance_threshold_m, above which the rounds do not
// stop at outer_tolerance_sigma and the result is not usable.
constexpr double kConvergedMaxResidualFactor = 3.0;
// A lever arm longer than this makes the result not usable, m.
constexpr double kMaxLeverArmM = 10.0;
// A plane group's extent (its points' bounding box) is grown by this for turn points and the
// information floor, m.
constexpr double kTurnPointBoxMarginM = 0.2;

// --- stages --------------------------------------------------------------------------------
// Lines of the flight's trajectory, with the LiDAR points inside each counted.
SegmentationResult SegmentFlight(const Flight& flight, const SegmentationOptions& options);

// Gives every cloud `trajectory` (the source of its poses, shared) and the manifest's time
// offset, so that the time offset can be estimated and the points re-posed.
void AttachTrajectory(const std::shared_ptr<const Trajectory>& trajectory,
                      double lidar_time_offset_s, std::vector<LineCloud>* clouds);
// The posed, voxel-thinned cloud of each line (voxel grid laid out with the manifest's
// initial extrinsics; turn clouds with TurnsBetween(...) as `lines`), each holding the
// flight's trajectory (AttachTrajectory: `trajectory`, or a copy of the flight's when null).
// Lines without points get an empty cloud.
std::vector<LineCloud> BuildLineClouds(const Flight& flight, const std::vector<FlightLine>& lines,
                                       const LineCloudOptions& options,
                                       ProgressSink* progress = nullptr,
                                       std::shared_ptr<const Trajectory> trajectory = nullptr);

// Georeferences every line with `extrinsics` and detects its planes, several lines at a time
// (`progress` is then called from several threads).
std::vector<PlaneDetectionResult> DetectPlanesInLines(const std::vector<LineCloud>& clouds,
                                                      const Extrinsics& extrinsics,
                                                      const PlaneDetectionOptions& options,
                                                      ProgressSink* progress = nullptr);
// All planes of all lines in one list (the input of AssociatePlanes).
std::vector<DetectedPlane> AllPlanes(const std::vector<PlaneDetectionResult>& detections);

// Clouds split by beam: each line's points in `groups` sets of adjacent elevation angles
// (VLP-16 table for laser ids < 16, else contiguous id ranges). The split only describes the
// sub-clouds, it copies no point: sub-cloud ids 0, 1, ... name (flight line, beam group) pairs
// in line order, then group order; empty groups get no id. Planes detected per sub-cloud
// (DetectPlanesInBeamGroups) have the sub-cloud id as line_id and point indices into the whole
// flight line's cloud, so MakeSolverInput and the reports read the whole-line clouds, given
// flight_line_of.
struct BeamSplit {
  int groups = 1;
  std::vector<int> group_of_laser;       // per laser id: its beam group, 0 .. groups-1
  std::vector<int> flight_line_of;       // per sub-cloud id: its flight line (LineCloud line.id)
  std::vector<int> beam_group_of;        // per sub-cloud id: its beam group, 0 .. groups-1
  std::vector<std::size_t> cloud_of;     // per sub-cloud id: its flight line's index in `clouds`
  std::vector<std::size_t> point_count;  // per sub-cloud id: its number of points

  std::size_t size() const { return flight_line_of.size(); }
  // The indices (ascending) of sub-cloud `id`'s points in its flight line's cloud; `clouds`
  // must be those that were split. Throws Error for an unknown id.
  std::vector<std::uint32_t> PointIndices(const std::vector<LineCloud>& clouds, int id) const;
};
BeamSplit SplitByBeam(const std::vector<LineCloud>& clouds, int groups);

// DetectPlanesInLines on the sub-clouds of `split` (made from `clouds`), without copying them:
// each worker gathers and georeferences one sub-cloud's points at a time. Result k is
// sub-cloud k's; its planes' line_id is the sub-cloud id and their point_indices (ascending)
// index the flight line's cloud. Same planes as detecting in copied sub-clouds.
std::vector<PlaneDetectionResult> DetectPlanesInBeamGroups(const std::vector<LineCloud>& clouds,
                                                           const BeamSplit& split,
                                                           const Extrinsics& extrinsics,
                                                           const PlaneDetectionOptions& options,
                                                           ProgressSink* progress = nullptr);

// The planes of one outer round of RunCalibrationOnClouds, found by the same code (the
// controller calls it each round), so that a caller can step through the stages (the desktop
// app's "Detect planes"): with `extrinsics` the round's starting estimate (the initial
// extrinsics in round 0), planes are detected per (line, beam group) when
// options.beam_groups > 1, the round splits by beam (options.beam_group_rounds) and `manual`
// is empty, else per whole line; in round 0 with the detection and association thresholds
// scaled by options.initial_detection_factor and initial_association_factor. Then associated
// across groups and lines, `manual` first (manual references name planes of whole lines; an
// unknown reference throws Error; after round 0 the controller first maps them to the new
// planes, TranslateManualAssociations). In a split round a group needs planes of
// association.min_lines_per_group distinct flight lines unless
// options.split_groups_count_flight_lines is false (then beam groups of one flight line may
// make a group). Throws Error on bad options, Cancelled when `progress` asks to stop.
struct RoundPlanes {
  bool beam_split = false;  // planes' line_id are split sub-cloud ids (else flight lines)
  BeamSplit split;          // the split (beam_split only); point indices are the whole lines'
  PlaneDetectionOptions detection;  // the options the planes were detected with
  AssociationOptions association_options;
  // Per plane line_id: the flight line association counts (empty: line ids are counted).
  std::vector<int> association_flight_line_of;
  std::vector<PlaneDetectionResult> detections;  // per cloud (sub-cloud) detected in
  std::vector<DetectedPlane> planes;             // AllPlanes(detections)
  AssociationResult association;
  double detect_seconds = 0.0;     // wall time of the detection, s
  double associate_seconds = 0.0;  // wall time of the association, s
  bool refitted = false;           // the previous round's planes refitted, not detected anew
  // Refitted: each plane's RMS when it was detected (the refit's yardstick), m.
  std::vector<double> detected_rms_m;

  // The flight line of a plane's line_id (a sub-cloud id when beam_split).
  int FlightLineOf(int cloud_id) const;
  // Per plane line_id, its flight line, as MakeSolverInput takes it (empty: identity).
  const std::vector<int>& FlightLineMap() const;
};
// What the controller's first round holds fixed whatever the options: the lever arm, the time
// offset and the trajectory correction (its planes come from wide thresholds and angles
// degrees off; the later rounds solve everything).
void HoldForFirstRound(SolverOptions* options);
// The sampling the controller's round uses (the first round's own point cap).
SamplingOptions SamplingInRound(const SamplingOptions& options, int round);

RoundPlanes DetectRoundPlanes(const std::vector<LineCloud>& clouds, const Extrinsics& extrinsics,
                              const PipelineOptions& options, int round = 0,
                              const ManualAssociations& manual = {},
                              ProgressSink* progress = nullptr);

// The `previous` round's planes with the same points, each refitted to its points
// georeferenced at `extrinsics` (the clouds posed as the round will use them), and associated
// again (`manual` names planes of the previous round, which keep their ids); nullopt when a
// plane's points fit it worse than when it was detected by more than `max_rms_growth_m` (RMS;
// refits in a row are measured against the detection), or beyond the detection's max_rms_m:
// then they were deformed, not only moved, and a detection may find other points. The controller's
// later rounds use it (PipelineOptions::refit_max_rms_growth_m).
std::optional<RoundPlanes> RefitRoundPlanes(const std::vector<LineCloud>& clouds,
                                            const RoundPlanes& previous,
                                            const Extrinsics& extrinsics, double max_rms_growth_m,
                                            const ManualAssociations& manual = {});

// Solver input from the associated planes: sampled points with their poses (and the body's
// motion, for clouds with a trajectory), and initial plane parameters per group (fitted to the
// group's points georeferenced with `extrinsics`).
// `flight_line_of`: per plane line_id, the flight line whose cloud its point_indices index
// (RoundPlanes::FlightLineMap() of split planes); empty = line ids are flight lines. The
// points' SolverPoint::line_id is the flight line. The groups are taken on `threads` threads
// (0: one per core, at most 4); the same input for any count.
struct SolverInput {
  std::vector<SolverPoint> points;
  std::vector<Eigen::Vector4d> initial_planes;  // per group: normal, offset
};
SolverInput MakeSolverInput(const std::vector<LineCloud>& clouds,
                            const std::vector<DetectedPlane>& planes,
                            const AssociationResult& association, const Extrinsics& extrinsics,
                            const SamplingOptions& options,
                            const std::vector<int>& flight_line_of = {}, int threads = 0);
// Adds the points of `turns` that lie on the groups' planes (SamplingOptions::turn_points;
// `max_distance_m` > 0), georeferenced with `extrinsics`; each point's line_id is its turn's.
// Returns how many were added. The turns' points are matched on `threads` threads (0: one
// per core, at most 4); the same points for any count, holding one turn's matches at a time
// (detail::MatchTurnPoints and AddMatchedTurnPoints do it in two steps).
std::size_t AddTurnPoints(const std::vector<LineCloud>& turns, const Extrinsics& extrinsics,
                          const SamplingOptions& options, double max_distance_m, SolverInput* input,
                          int threads = 0);

// One solve from `initial` (MakeSolverInput + SolveExtrinsics; `flight_line_of` as there).
// Throws Error when there are no associated planes.
SolverResult SolveCalibration(const std::vector<LineCloud>& clouds,
                              const std::vector<DetectedPlane>& planes,
                              const AssociationResult& association, const Extrinsics& initial,
                              const SamplingOptions& sampling, const SolverOptions& options,
                              const SolverIterationCallback& callback = nullptr,
                              const std::vector<int>& flight_line_of = {});

// The flight's information floor (InformationFloor) at `extrinsics` and the time offset
// correction the clouds are posed at: every point of the associated planes in the lines and
// every turn point within `turn_gate_m` of a group's plane (inside the group's extent, from
// `input`, the solve's input), each with the INS record nearest its pose time. `planes`: the
// solved planes per group. Not computed (computed = false) without a trajectory. The clouds
// are read on `threads` threads (0: one per core, at most 4); the same bits for any count.
// `noise` with the slow INS error the solver assumes when its trajectory correction is on
// (solver.trajectory_sigma_m and _correlation_time_s, solver.ins_sigma_roll_pitch_deg and
// _heading_deg as Gauss-Markov errors), so that the floor and the reported sigma assume the
// same errors; without the correction, `noise` unchanged.
FloorNoise WithSlowInsError(FloorNoise noise, const SolverOptions& solver);
// The solver's INS record noise (SolverOptions::record_noise): the floor's noise per record,
// at the trajectory's record spacing (its span over its records); off without
// solver.record_noise_weighting or a trajectory of two records.
RecordNoise RecordNoiseOf(const FloorNoise& noise, const SolverOptions& solver,
                          const Trajectory* trajectory);
struct InformationFloorEstimate {
  bool computed = false;
  ParameterVector sigma = ParameterVector::Constant(std::numeric_limits<double>::quiet_NaN());
  std::size_t points = 0;   // points in it
  std::size_t records = 0;  // INS records they were posed from
  FloorNoise noise;
};
InformationFloorEstimate EstimateInformationFloor(
    const std::vector<LineCloud>& clouds, const std::vector<LineCloud>& turn_clouds,
    const std::vector<DetectedPlane>& detected, const AssociationResult& association,
    const std::vector<int>& flight_line_of, const SolverInput& input,
    const std::vector<Eigen::Vector4d>& planes, const Extrinsics& extrinsics,
    const std::array<bool, kSolverParameterCount>& fixed, double turn_gate_m,
    const FloorNoise& noise, int threads = 0);

// --- the controller ------------------------------------------------------------------------
struct OuterIteration {
  int index = 0;
  Extrinsics estimate;               // after this round's solve
  double lidar_time_offset_s = 0.0;  // after this round's solve (manifest's + correction), s
  double cost = 0.0;                 // final cost of this round's solve, m^2
  int solver_iterations = 0;
  std::size_t planes_detected = 0;
  bool planes_refitted = false;  // the last round's planes refitted, not detected anew
  std::size_t groups = 0;
  std::size_t points_used = 0;
  std::size_t turn_points_used = 0;   // of points_used, from the turns
  ResidualStatistics residuals;       // point-to-plane, after this round's solve
  double max_angle_change_deg = 0.0;  // vs the previous round
  double max_lever_change_m = 0.0;
  double time_offset_change_s = 0.0;
  // The time offset the round's solve started from when a scan (ScanTimeOffset) moved it, as
  // lidar_time_offset_s; NaN when no scan moved it.
  double scanned_lidar_time_offset_s = std::numeric_limits<double>::quiet_NaN();
};

// Separation of the associated planes of two lines (the misfit wrong extrinsics cause).
// What it measures, in the words the reports print (calibration.yaml, report.json, the app):
constexpr const char* kLinePairSeparationDefinition =
    "line-pair separation: for each plane seen by both lines (the last round's association), "
    "a plane is fitted to each line's points of it, georeferenced with the initial (before) or "
    "the calibrated (after) extrinsics and time offset; the separation is the mean distance of "
    "each fit's centroid from the other fit, averaged over the planes the lines share, m. It "
    "includes the point noise left on each fit and the trajectory's error between the lines, "
    "so it does not reach 0.";
struct LinePairSeparation {
  int line_a = 0;
  int line_b = 0;
  int shared_groups = 0;
  double mean_before_m = 0.0;  // with the initial extrinsics
  double mean_after_m = 0.0;   // with the calibrated extrinsics
};

// The repeatability check ("split test"): the last solve's points of each line (and turn) cut
// at the line's median point time, the two halves solved apart from the calibrated values with
// the same planes and options, and their difference against its 1 sigma,
// sqrt(sigma_first^2 + sigma_second^2). Within about 3 sigma the flight repeats itself; more
// says a half holds something the model does not (a trajectory jump, a moving object, a wrong
// association).
struct SplitTest {
  bool computed = false;
  std::string message;  // why it was not computed, or the solves' failure
  ParameterVector first_half = ParameterVector::Zero();   // roll .. z, time offset correction
  ParameterVector second_half = ParameterVector::Zero();  // deg, m, s
  ParameterVector sigma_first = ParameterVector::Zero();  // 1 sigma of each half
  ParameterVector sigma_second = ParameterVector::Zero();
  ParameterVector difference = ParameterVector::Zero();  // first - second
  // |difference| / its 1 sigma; NaN for parameters held fixed or not determined in a half.
  ParameterVector ratio = ParameterVector::Constant(std::numeric_limits<double>::quiet_NaN());
  std::size_t points_first = 0, points_second = 0;
  int worst_parameter = -1;  // the largest ratio's parameter, -1 when none
  double worst_ratio = std::numeric_limits<double>::quiet_NaN();
  static constexpr double kAgreementLimit = 3.0;  // ratios above this are a warning
  bool Agrees() const { return !(worst_ratio > kAgreementLimit); }
  // One or two sentences for the reports: the largest difference against its sigma, and a
  // warning when it is above kAgreementLimit.
  std::string Summary() const;
};
// Runs the split test on a solve's input (see SplitTest); `solve` is its result, `options`
// the options it was solved with. Never throws for bad data (computed = false, message says).
SplitTest RunSplitTest(const std::vector<SolverPoint>& points, const SolverResult& solve,
                       const SolverOptions& options);

struct InputFile {
  std::string role;  // "manifest", "lidar", "trajectory", "calibration_xml"
  std::string path;
  std::uint64_t size_bytes = 0;
  std::string sha256;
};

// The flight's files as the calibration file records them: manifest, lidar, trajectory and
// calibration_xml (those named and present), with their sizes and SHA-256. Throws Cancelled
// once `stop` is set.
std::vector<InputFile> FlightInputs(const FlightManifest& manifest,
                                    const std::atomic<bool>* stop = nullptr);
std::vector<InputFile> FlightInputs(const Flight& flight);

struct StageTiming {
  std::string stage;
  double seconds = 0.0;
  // Peak resident memory of the process during the stage (Linux VmHWM, reset at each stage
  // start; where the kernel refuses the reset, the peak since the process started), bytes;
  // 0 = not measured.
  std::uint64_t peak_rss_bytes = 0;
};

// What the line clouds kept (RunCalibration, CalibrateFlightFile).
struct LineCloudSummary {
  std::uint64_t raw_points = 0;        // LiDAR points inside the lines' time spans
  std::uint64_t kept_points = 0;       // in the clouds: one per voxel, at most max_points per line
  std::uint64_t bytes = 0;             // heap bytes of the clouds' points
  std::uint64_t build_peak_bytes = 0;  // streaming: most the builder held while reading, bytes
  std::uint64_t late_points = 0;       // streaming: dropped, came after their line was finished
};

struct CalibrationResult {
  bool usable = false;  // a calibration worth writing
  std::string message;  // why not, or the solver's verdict
  std::string flight_name;
  Extrinsics initial;
  Extrinsics estimate;
  // LiDAR time + this = trajectory time, s: the manifest's value and the calibrated one
  // (solve.time_offset_s is the correction; its 1 sigma and verdict are the solve's 7th).
  double initial_lidar_time_offset_s = 0.0;
  double lidar_time_offset_s = 0.0;
  // The LiDAR clock checked against the trajectory through the recording's own GPS fixes
  // (GpsFixComparison::BriefReport, core/flight/gps_fix_check.h); empty without fixes.
  std::string lidar_clock_check;
  SolverResult solve;  // the last round's solve (sigma, correlation, observability)
  InformationFloorEstimate information_floor;  // the best 1 sigma this flight could give
  SplitTest split_test;                        // repeatability: the lines' halves solved apart
  std::vector<OuterIteration> history;
  std::vector<FlightLine> lines;
  std::vector<LinePairSeparation> line_pairs;
  std::vector<InputFile> inputs;
  std::vector<StageTiming> timings;
  LineCloudSummary line_clouds;
  PipelineOptions options;
  std::string software_version;

  bool IsSolutionUsable() const { return usable; }
  std::string BriefReport() const;  // a short human summary
};

// Receives progress from RunCalibration. Calls come from the worker thread and carry copies,
// so they can be forwarded to another thread as they are. Defaults do nothing.
class CalibrationObserver : public ProgressSink {
 public:
  void Update(const std::string& stage, double fraction) override {}
  virtual void OnSolverIteration(int outer_iteration, const SolverIteration& iteration) {}
  virtual void OnOuterIteration(const OuterIteration& iteration) {}
  virtual void OnLines(const std::vector<FlightLine>& lines) {}
};

// Throws Error("<source>: key 'initial_body_from_lidar.<name>': <problem>") for the first
// initial value InitialExtrinsicProblem (core/geometry/pose.h) refuses. Every entry point
// below checks its initial extrinsics with it before any work.
void CheckInitialExtrinsics(const Extrinsics& initial, const std::string& source);

// Runs every stage. Never throws for bad data: a flight with no usable lines or no associated
// planes, or a failed solve, comes back with usable = false and a clear message. Throws Error
// on bad options and Cancelled when the observer asks to stop (within about a second).
CalibrationResult RunCalibration(const Flight& flight, const PipelineOptions& options,
                                 const ManualAssociations& manual = {},
                                 CalibrationObserver* observer = nullptr);

// The same from a flight manifest, streaming: reads the trajectory, segments the lines from
// it, then reads the LiDAR recording once, routing each point by its time into its line's
// voxel grid (LineCloudBuilder; points outside the lines are dropped as they are read), so
// memory grows with the kept voxels, not with the raw points. Same results as LoadFlight +
// RunCalibration with the same options (the same clouds, point counts and extrinsics), except
// that OnLines comes after the LiDAR is read and load.max_points must be 0 (the point budget
// needs the whole flight in memory; Error otherwise). A line is finished (thinned, its build
// state freed) once the reader's batches are kStreamLineFinishLagS past its end; points that
// come even later for it are dropped and counted in result.line_clouds.late_points (0 for
// recordings in time order). Throws Error for bad files (as
// LoadFlight) and Cancelled when the observer asks (polled at least every LiDAR batch).
// Timings: "read trajectory", "segment lines", "build line clouds" (reading the LiDAR), then
// RunCalibrationOnClouds's stages.
constexpr double kStreamLineFinishLagS = 10.0;  // s
CalibrationResult CalibrateFlightFile(const std::string& manifest_path,
                                      const PipelineOptions& options, const LoadFlightOptions& load,
                                      const ManualAssociations& manual = {},
                                      CalibrationObserver* observer = nullptr);

// The same in two steps, so that an application can show a flight, let the user tune and
// decide on its planes, and calibrate exactly what the CLI calibrates: PrepareFlightFile
// reads and streams the files once (CalibrateFlightFile's stages up to the line clouds),
// CalibratePreparedFlight runs the rest on a copy. CalibrateFlightFile is the two in a row.
struct PreparedFlight {
  FlightManifest manifest;
  std::shared_ptr<const Trajectory> trajectory;  // the flight's, shared by the clouds
  SegmentationResult segmentation;               // every line found, with its point count
  std::vector<FlightLine> lines;                 // the lines with points: one per cloud
  std::vector<LineCloud> clouds;                 // of `lines`, in their order
  std::vector<LineCloud> turn_clouds;            // of the turns between them (turn_points)
  LineCloudSummary line_clouds;
  FlightLoadStats load;  // the LiDAR pass
  std::vector<InputFile> inputs;
  std::vector<StageTiming> timings;  // "read trajectory", "segment lines", "build line clouds"
};
// Throws as CalibrateFlightFile does for bad options and files, Cancelled when asked. The
// options used are segmentation, line_cloud and sampling (turn clouds).
PreparedFlight PrepareFlightFile(const std::string& manifest_path, const PipelineOptions& options,
                                 const LoadFlightOptions& load,
                                 CalibrationObserver* observer = nullptr);
// The calibration of a prepared flight from `initial` (its manifest's initial extrinsics for
// the CLI's result); the clouds are copied. Never throws for bad data (as RunCalibration).
CalibrationResult CalibratePreparedFlight(const PreparedFlight& flight, const Extrinsics& initial,
                                          const PipelineOptions& options,
                                          const ManualAssociations& manual = {},
                                          CalibrationObserver* observer = nullptr);
CalibrationResult CalibratePreparedFlight(PreparedFlight&& flight, const Extrinsics& initial,
                                          const PipelineOptions& options,
                                          const ManualAssociations& manual = {},
                                          CalibrationObserver* observer = nullptr);

// Peak resident memory of this process since the last ResetPeakRss() (or since it started),
// bytes; 0 where /proc/self/status is not readable. The calibration never resets it.
std::uint64_t PeakRssBytes();
// Resident memory of this process now, bytes; 0 where /proc/self/statm is not readable.
std::uint64_t ResidentBytes();
// Resets the peak to the current resident size (Linux /proc/self/clear_refs); false where the
// kernel does not allow it (PeakRssBytes then keeps the peak since the start). For benchmarks
// that run several calibrations in one process; a whole-process measurement then no longer
// sees the peaks before the reset.
bool ResetPeakRss();

// The same on data already in memory (used by RunCalibration and by tests with synthetic data).
// The clouds are taken by value: when the time offset is estimated, each round re-poses them
// at the latest estimate (RePoseLineCloud); move them in when they are not needed afterwards.
// `turn_clouds`: the clouds of the turns between the lines (TurnsBetween), for
// SamplingOptions::turn_points.
CalibrationResult RunCalibrationOnClouds(std::vector<LineCloud> clouds, const Extrinsics& initial,
                                         const PipelineOptions& options,
                                         const ManualAssociations& manual = {},
                                         CalibrationObserver* observer = nullptr,
                                         std::vector<LineCloud> turn_clouds = {});

}  // namespace boresight

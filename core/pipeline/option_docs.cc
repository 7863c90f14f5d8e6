// The documentation of every option key and of the fixed thresholds: one table that the CLI
// (`boresight options`, `calibrate --print-options`), the desktop app's tooltips and
// docs/options.md read. Defaults come from a default PipelineOptions, values of fixed
// thresholds from their constants: nothing here repeats a number.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "core/calibration/extrinsics_solver.h"
#include "core/calibration/information_floor.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/pipeline_internal.h"
#include "core/planes/plane_detection.h"
#include "core/util/error.h"

namespace boresight {
namespace {

struct Text {
  std::string unit;
  std::string description;
};

// Per option key: unit and description (what it does, when to change it, the trade-off).
// The keys of the solver's fixed and prior families are filled in by OptionTexts().
const std::map<std::string, Text>& OptionTexts() {
  static const std::map<std::string, Text> texts = [] {
    std::map<std::string, Text> t = {
        // segmentation
        {"segmentation.max_heading_deviation_deg",
         {"deg",
          "How far a record's heading may stray from its line's mean heading and still belong "
          "to the line. Raise it for a platform that crabs or weaves in wind; lower it to keep "
          "only the straightest stretches."}},
        {"segmentation.max_heading_rate_degps",
         {"deg/s",
          "A heading rate above this marks a turn, which ends the line. Raise it if gusts break "
          "lines apart; lower it to cut lines cleaner at the turns."}},
        {"segmentation.max_height_deviation_m",
         {"m",
          "How far a record's height may stray from its line's mean height. Raise it for "
          "terrain-following flights; lower it to keep lines strictly level."}},
        {"segmentation.max_vertical_rate_mps",
         {"m/s", "A vertical speed above this marks a climb or descent, which is no line."}},
        {"segmentation.min_speed_mps",
         {"m/s",
          "Slower records (hover, take-off, landing) are no line. Lower it for slow multicopter "
          "surveys."}},
        {"segmentation.min_duration_s",
         {"s",
          "Shorter stretches are dropped: they see few planes. Lower it only for a flight with "
          "few long lines."}},
        {"segmentation.rate_window_s",
         {"s",
          "The window over which heading and vertical rates are measured: longer smooths INS "
          "noise but blurs where a turn starts."}},
        {"segmentation.trim_s",
         {"s",
          "Cut from both ends of every line, so that the start and end of the turns stay out."}},
        // line clouds
        {"line_cloud.voxel_size_m",
         {"m",
          "One raw point is kept per voxel of this size in each line's cloud. Smaller keeps "
          "more detail at the cost of memory and time; 0 keeps every point."}},
        {"line_cloud.min_range_m",
         {"m", "Closer returns (the airframe, the landing gear) are dropped."}},
        {"line_cloud.max_range_m",
         {"m",
          "Farther returns are dropped: far points are sparse and noisy, and an angle error "
          "moves them most."}},
        {"line_cloud.max_points",
         {"count",
          "At most this many points per line after the voxel grid, evenly thinned; bounds the "
          "memory of long lines. 0 = no limit."}},
        {"line_cloud.threads",
         {"count",
          "Threads that pose the LiDAR points while the recording is read (the voxel grids' "
          "thread and helpers; the reader has its own); 0 = one per core (at most 4). The "
          "clouds are the same whatever the count."}},
        // plane detection
        {"planes.method",
         {"text",
          "The PCL sample consensus estimator that finds planes: RANSAC, LMEDS, MSAC, RRANSAC, "
          "RMSAC, MLESAC or PROSAC. RANSAC is the tested default."}},
        {"planes.distance_threshold_m",
         {"m",
          "A point this close to a candidate plane is one of its inliers (the thesis used "
          "7 cm). Raise it for a noisier sensor; too large merges nearby surfaces into one "
          "blurred plane."}},
        {"planes.max_iterations",
         {"count",
          "Sample consensus iterations per extracted plane: more finds planes more reliably in "
          "cluttered clouds, at the cost of detection time."}},
        {"planes.min_points",
         {"count",
          "Planes with fewer points (after splitting into connected pieces) are dropped."}},
        {"planes.max_planes",
         {"count", "At most this many planes are extracted per line (per beam group when split)."}},
        {"planes.voxel_size_m",
         {"m",
          "Extra voxel thinning before plane detection only (the solver still samples the line "
          "cloud's points): larger is faster, smaller finds smaller planes. 0 = off."}},
        {"planes.cluster_tolerance_m",
         {"m",
          "Inliers closer than this to each other are one connected piece; separate pieces "
          "(two roofs at one height) become separate planes."}},
        {"planes.min_extent_m",
         {"m",
          "Both in-plane extents of a plane must reach this: smaller patches constrain little "
          "and are often clutter."}},
        {"planes.max_rms_m",
         {"m",
          "Planes whose refit RMS distance is larger are dropped (curved or rough surfaces, "
          "vegetation)."}},
        {"planes.seed",
         {"number",
          "Random seed of the sample consensus: the same seed gives the same planes. Change it "
          "to see how much a result depends on the random draws."}},
        {"planes.stop_fraction",
         {"fraction",
          "Plane extraction in a line stops when fewer than this fraction of its points remain."}},
        {"planes.max_failed_attempts",
         {"count",
          "Stop after this many model fits in a row that give no plane: bounds the work on a "
          "cloud without planes (e.g. one smeared by wrong extrinsics)."}},
        {"planes.consensus_cell_m",
         {"m",
          "Each plane's model is drawn from the square cell of this side with the most points "
          "left, then its points are taken from the whole line: small planes are found in a "
          "few dozen draws. 0 draws from the whole line (the thesis's way, slower)."}},
        {"planes.threads",
         {"count",
          "Lines detected at once (and lines read at once for the information floor, and "
          "threads matching the turns' points to the planes); 0 = one per core (at most 4). "
          "The results are the same whatever the count."}},
        // association
        {"association.max_normal_angle_deg",
         {"deg",
          "Planes of two lines are one surface only if their normals differ by less than this. "
          "Wrong extrinsics tilt planes seen from opposite lines apart; too large links "
          "different surfaces."}},
        {"association.max_distance_m",
         {"m", "... and only if their centroids lie, on average, this close to the other plane."}},
        {"association.extent_margin_m",
         {"m", "... and only if their bounding boxes overlap when grown by this."}},
        {"association.min_lines_per_group",
         {"count",
          "A plane group must be seen in at least this many flight lines: a plane seen in one "
          "line says nothing about the extrinsics."}},
        // sampling
        {"sampling.max_points_per_plane",
         {"count",
          "At most this many points of each detected plane (one line) feed the solver, evenly "
          "spread: more costs solve time and adds little. 0 = all."}},
        {"sampling.first_round_max_points_per_plane",
         {"count",
          "The first round's cap instead: it solves the angles alone, only to within the later "
          "rounds' reach, so fewer points do. 0 = sampling.max_points_per_plane."}},
        {"sampling.min_point_spacing_m",
         {"m",
          "An extra voxel grid on each plane's points before sampling, so that densely scanned "
          "patches do not dominate. 0 = off."}},
        {"sampling.turn_points",
         {"bool",
          "Add the points of the turns between lines that lie on the lines' planes once the "
          "angles have settled. Banking and turning, they separate the time offset and lever "
          "arm z from x."}},
        {"sampling.turn_max_duration_s",
         {"s", "Only turns (the time between two lines) up to this long give points."}},
        {"sampling.turn_max_distance_m",
         {"m",
          "A turn point joins a plane group within this distance of its plane. 0 = "
          "planes.distance_threshold_m."}},
        // solver
        {"solver.loss",
         {"text",
          "Robust loss on the point-to-plane residuals: none, huber or cauchy. Huber keeps "
          "stray points from dominating; cauchy down-weights them more, for planes with much "
          "clutter."}},
        {"solver.loss_scale_m",
         {"m",
          "The residual where the robust loss starts to bend: about two to three times the "
          "point noise."}},
        {"solver.fixed.time_offset_s",
         {"bool",
          "Hold the LiDAR time offset at the manifest's time.lidar_time_offset_s instead of "
          "estimating a correction: for a known timing, or a flight without turns to see it."}},
        {"solver.prior.time_offset_s.enabled",
         {"bool",
          "Add a prior (value_s +- sigma_s) on the time offset correction instead of fixing "
          "it."}},
        {"solver.prior.time_offset_s.value_s",
         {"s", "The prior's value: a correction to the manifest's time.lidar_time_offset_s."}},
        {"solver.prior.time_offset_s.sigma_s",
         {"s",
          "The prior's 1 sigma: small holds the correction near the value, large lets the "
          "flight decide."}},
        {"solver.time_offset_range_s",
         {"s",
          "The largest time offset correction searched. A larger one is a timing error (leap "
          "seconds, UTC vs GPS time), not a latency: the calibration stops and says so."}},
        {"solver.max_sigma_time_offset_s",
         {"s", "A time offset with a larger 1 sigma is reported as not determined."}},
        {"solver.trajectory_correction",
         {"bool",
          "Estimate a slowly wandering INS position error with the extrinsics, so that it is "
          "not read as boresight or lever arm. A manifest stating its trajectory error sets "
          "it; off for an ideal (simulated) INS."}},
        {"solver.trajectory_sigma_m",
         {"m",
          "The slow INS position error per axis, 1 sigma: larger lets the correction absorb "
          "more and leaves the lever arm less determined. A manifest's "
          "trajectory.position_error_sigma_m replaces it (trajectory_prior_from_manifest)."}},
        {"solver.trajectory_correlation_time_s",
         {"s",
          "How long the INS position error takes to wander (Gauss-Markov correlation time). A "
          "manifest's trajectory.position_error_correlation_time_s replaces it "
          "(trajectory_prior_from_manifest)."}},
        {"solver.trajectory_knot_spacing_s",
         {"s",
          "The correction is linear between knots this far apart: shorter follows faster "
          "wander, with more unknowns. About a twelfth of the correlation time: at 10 s "
          "(60 s wander) the wander left between the knots moved the yaw twice as far."}},
        {"solver.attitude_correction",
         {"bool",
          "With the trajectory correction, estimate the INS roll and pitch's slow wander too "
          "(body frame, as an INS states them), with the prior solver.ins_sigma_roll_pitch_deg "
          "and the same correlation time: roll and pitch's 1 sigma then carries the part of "
          "that wander no flight separates from the boresight, and a wander that differs "
          "from line to line is not read as boresight yaw or lever arm. Measured on our "
          "realistic simulation (seeds 1-5, roll and pitch alone): the largest angle error "
          "0.0188 -> 0.0066 deg; "
          "the solve about 1.6 times as long."}},
        {"solver.attitude_correction_heading",
         {"bool",
          "With solver.attitude_correction, estimate the heading's wander too (about the "
          "body's z axis, prior solver.ins_sigma_heading_deg): in a turn a heading error looks "
          "like the time offset times the turn rate. Off: the yaw keeps the heading's share "
          "and the time offset reads the turns' heading wander as its own (on our realistic "
          "simulation, seeds 1-5: on, every error within 2.5 sigma and the time offset within "
          "0.15 ms; off, one time offset 3.6 sigma off)."}},
        {"solver.record_noise_weighting",
         {"bool",
          "Weigh the points of one plane and line posed from the same INS record as one "
          "observation of their mean: they share that record's error (the noise per record "
          "information_floor.ins_sigma_* states, against information_floor.range_sigma_m). "
          "Off: each counts as if its error were its own, and the planes seen in bursts, a "
          "few records per scanner turn, weigh as if they had been seen far more often. "
          "Measured on our realistic simulation (seeds 1-15): lever arm x rms 6.6 -> 5.5 mm, "
          "the time offset's 0.100 -> 0.069 ms, the largest error 3.31 -> 2.86 sigma."}},
        {"solver.max_iterations", {"count", "Levenberg-Marquardt iterations per solve, at most."}},
        {"solver.function_tolerance",
         {"ratio", "A solve stops when the cost changes relatively less than this."}},
        {"solver.parameter_tolerance",
         {"ratio", "... or when the step is relatively smaller than this."}},
        {"solver.extrinsics_step_tolerance_deg",
         {"deg",
          "... or when two successive steps move no angle more than this (and the lever arm "
          "and time offset within the next two): the planes can crawl on long after the "
          "calibration has settled. 0 = off."}},
        {"solver.extrinsics_step_tolerance_m", {"m", "The lever-arm part of that stop."}},
        {"solver.extrinsics_step_tolerance_s", {"s", "The time-offset part of that stop."}},
        {"solver.num_threads",
         {"count",
          "Threads that evaluate the point-to-plane residuals and their Jacobians for Ceres "
          "(whose own linear algebra runs on one thread); 0 = one per core (at most 4). The "
          "results are the same bits whatever the count."}},
        {"solver.cluster_duration_s",
         {"s",
          "For the uncertainty, a line's points are split into clusters this long whose errors "
          "count as correlated (INS errors move them together): longer is more cautious."}},
        {"solver.analytic_derivatives",
         {"bool",
          "Point-to-plane derivatives written out (true) or by Ceres' automatic "
          "differentiation (false: the same solve, 3-4x slower; for checking)."}},
        {"solver.points_per_residual_block",
         {"count",
          "Points on the same plane (and trajectory-correction knots) share a residual block of "
          "up to this many, each with its own robust loss; 1 gives every point its own block, as "
          "before (the same minimum, slower)."}},
        {"solver.compress_residual_blocks",
         {"bool",
          "A shared residual block with more points than parameters hands Ceres an equivalent "
          "block of as many rows as parameters, plus one (the same cost, gradient and "
          "Gauss-Newton steps to rounding): Ceres' own linear algebra, on one thread, has fewer "
          "rows to read. false: every point's row, as before."}},
        {"solver.jackknife",
         {"bool",
          "Also estimate the uncertainty by leaving out one (plane group, line) block at a "
          "time; each reported 1 sigma is the largest of the estimates."}},
        {"solver.jackknife_min_blocks",
         {"count",
          "The jackknife needs at least this many (plane group, line) blocks: with fewer, "
          "leaving one out removes so much data that it is far too cautious."}},
        {"solver.jackknife_lines",
         {"bool",
          "Also leave out one whole line or turn at a time (every plane it sees): an INS error "
          "is shared by all of them. Each reported 1 sigma is then the largest of four "
          "estimates."}},
        {"solver.jackknife_min_lines",
         {"count", "The line jackknife needs at least this many lines and turns."}},
        {"solver.max_sigma_angle_deg",
         {"deg", "An angle with a larger 1 sigma is reported as not determined."}},
        {"solver.max_sigma_lever_m",
         {"m",
          "A lever-arm component with a larger 1 sigma is reported as not determined: it is "
          "known no better than with a careful tape measure (1-2 cm)."}},
        {"solver.max_correlation",
         {"ratio",
          "Two parameters correlated more than this (absolute) are reported as poorly "
          "separated by the flight."}},
        {"solver.point_sigma_m",
         {"m", "The expected point noise: weights the priors against the points."}},
        {"solver.outlier_rejection_sigma",
         {"sigma",
          "After a first solve, points farther from their plane than this many robust sigmas "
          "(and than outlier_floor_m) are left out and the solve repeated: edges, pieces of "
          "other surfaces. Lower rejects more. 0 = off."}},
        {"solver.outlier_floor_m",
         {"m", "Points closer to their plane than this are never left out."}},
        {"solver.stabilizing_sigma_deg",
         {"deg",
          "A weak prior on every free angle at the initial value keeps directions the flight "
          "does not determine from wandering; negligible where it does. 0 = off."}},
        {"solver.stabilizing_sigma_m",
         {"m", "The same for the lever arm (about a tape measure's accuracy). 0 = off."}},
        {"solver.ins_sigma_roll_pitch_deg",
         {"deg",
          "The INS roll and pitch accuracy, 1 sigma. Its error turns the body frame, and the "
          "LiDAR with it, for every point of a line: its variance is added to the angles' "
          "variance times the share no flight averages away, 1 / lines, or with the "
          "trajectory correction (and without solver.attitude_correction) the variance of a "
          "Gauss-Markov error's mean over the flight (correlation time "
          "solver.trajectory_correlation_time_s). With solver.attitude_correction, the prior "
          "of the attitude correction. 0 = off."}},
        {"solver.ins_sigma_heading_deg",
         {"deg",
          "The INS heading accuracy, 1 sigma, added to the yaw's variance the same way (with "
          "solver.attitude_correction_heading, the prior of the heading correction). With the "
          "trajectory correction, the information floor takes both as its slow INS attitude "
          "error."}},
        // information floor
        {"information_floor.enabled",
         {"bool",
          "Compute the information floor: the best 1 sigma this flight's geometry could give "
          "with the noise below, reported beside the solve's 1 sigma."}},
        {"information_floor.range_sigma_m",
         {"m", "The range noise along the beam the information floor assumes."}},
        {"information_floor.ins_sigma_horizontal_m",
         {"m", "The INS position noise per record, east and north, the floor assumes."}},
        {"information_floor.ins_sigma_vertical_m",
         {"m", "The INS position noise per record, up, the floor assumes."}},
        {"information_floor.ins_sigma_roll_pitch_deg",
         {"deg", "The INS attitude noise per record about the level axes the floor assumes."}},
        {"information_floor.ins_sigma_heading_deg",
         {"deg", "The INS attitude noise per record about the vertical the floor assumes."}},
        // the rounds
        {"split_test",
         {"bool",
          "Run the repeatability check after the last round: each line's points cut at its "
          "median time and the two halves solved apart from the result with the same planes; "
          "their largest difference against its 1 sigma is reported, with a warning above 3 "
          "sigma. Costs two extra solves (about 1.5 s on the demo flight)."}},
        {"max_outer_iterations",
         {"count",
          "At most this many rounds of georeference, detect, associate and solve; each round "
          "detects the planes again with the latest extrinsics."}},
        {"outer_tolerance_deg",
         {"deg",
          "The rounds stop when no angle changed more than this (and no lever-arm component "
          "more than outer_tolerance_m)."}},
        {"outer_tolerance_m", {"m", "The lever-arm part of that stop (with outer_tolerance_deg)."}},
        {"outer_tolerance_sigma",
         {"sigma",
          "... or when no parameter changed more than this many of its 1 sigma: re-detecting "
          "planes moves the solution by about its 1 sigma each round, so more rounds only add "
          "time and a random walk. 0 = off."}},
        {"initial_association_factor",
         {"factor",
          "First round only: the association thresholds are multiplied by this, since planes "
          "seen with wrong initial extrinsics disagree more (up to about twice the error on "
          "opposite lines)."}},
        {"initial_detection_factor",
         {"factor",
          "First round only: plane detection's distance threshold and max RMS are multiplied "
          "by this, since wrong extrinsics on a pitched platform warp large planes by "
          "decimetres."}},
        {"refit_max_rms_growth_m",
         {"m",
          "From the third round on, the last round's planes keep their points and are only "
          "refitted when, at the new estimate, each plane's points fit it within this of the "
          "RMS they had when detected: they moved almost rigidly, and a detection would find the "
          "same points. "
          "0 = detect every round."}},
        {"beam_groups",
         {"count",
          "Planes are detected per group of adjacent beam elevations of each line, this many "
          "groups, so that a boresight error (which displaces what forward- and "
          "backward-looking beams see) does not blur a line's planes. 1 = whole lines; not "
          "applied with manual associations."}},
        {"beam_group_rounds",
         {"count", "Rounds, from the first, that detect per beam group. 0 = all rounds."}},
        {"split_groups_count_flight_lines",
         {"bool",
          "In rounds split by beam, a plane group needs planes of "
          "association.min_lines_per_group distinct flight lines; false lets beam groups of "
          "one flight line make a group."}},
        {"trajectory_prior_from_manifest",
         {"bool",
          "Where the manifest states trajectory.position_error_sigma_m or "
          "position_error_correlation_time_s, they replace solver.trajectory_sigma_m and "
          "solver.trajectory_correlation_time_s (an error of 0 turns the correction off). false "
          "keeps the options' values; `--set` of either option turns it off by itself."}},
    };
    const char* angle_names[3] = {"roll", "pitch", "yaw"};
    for (int i = 0; i < 6; ++i) {
      const std::string name = Extrinsics::ParameterName(i);
      t["solver.fixed." + name] = {
          "bool", i < 3 ? std::string("Hold the boresight ") + angle_names[i] +
                              " at its initial value instead of estimating it."
                        : "Hold lever arm " + name.substr(0, 1) +
                              " at its initial (measured) value instead of estimating it: for a "
                              "component the flight cannot determine and a tape can."};
    }
    for (int i = 0; i < 3; ++i) {
      const std::string base = std::string("solver.prior.") + Extrinsics::ParameterName(3 + i);
      t[base + ".enabled"] = {
          "bool", std::string("Add a prior (value_m +- sigma_m) on lever arm ") + "xyz"[i] +
                      ", e.g. a tape or total-station measurement, instead "
                      "of fixing it."};
      t[base + ".value_m"] = {"m", "The prior's value, body frame."};
      t[base + ".sigma_m"] = {"m",
                              "The prior's 1 sigma: small holds the component near the value, "
                              "large lets the flight decide."};
    }
    return t;
  }();
  return texts;
}

PipelineOptionDoc Fixed(const char* name, const char* unit, double value, const char* where,
                        const char* description) {
  std::ostringstream s;
  s.precision(17);
  s << value;
  return {name, unit, description, detail::ShortestNumberText(s.str()), where};
}

std::string EscapeCell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string detail::ShortestNumberText(const std::string& text) {
  if (text.find_first_of(".eE") == std::string::npos) return text;  // integers, names
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v)) return text;
  for (int precision = 1; precision <= 17; ++precision) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, v);
    if (std::strtod(buffer, nullptr) == v) return buffer;
  }
  return text;
}

std::vector<PipelineOptionDoc> PipelineOptionDocs() {
  const PipelineOptions defaults;
  std::vector<PipelineOptionDoc> docs;
  for (const std::string& key : PipelineOptionKeys()) {
    PipelineOptionDoc doc;
    doc.key = key;
    doc.default_value = detail::ShortestNumberText(GetPipelineOption(defaults, key));
    const auto it = OptionTexts().find(key);
    if (it != OptionTexts().end()) {
      doc.unit = it->second.unit;
      doc.description = it->second.description;
    }
    docs.push_back(doc);
  }
  return docs;
}

PipelineOptionDoc PipelineOptionDocOf(const std::string& key) {
  for (PipelineOptionDoc& doc : PipelineOptionDocs()) {
    if (doc.key == key) return doc;
  }
  throw Error("unknown option '" + key + "' (see `boresight options`)");
}

std::vector<std::string> DocumentedPipelineOptionKeys() {
  std::vector<std::string> keys;
  for (const auto& [key, text] : OptionTexts()) keys.push_back(key);
  return keys;
}

std::vector<PipelineOptionDoc> FixedThresholdDocs() {
  return {
      Fixed("kSettledMaxAngleChangeDeg", "deg", kSettledMaxAngleChangeDeg,
            "core/pipeline/pipeline.cc",
            "The time offset, the trajectory correction and the turn points join the solve "
            "only after a round that moved no angle more than this: a tenth of a degree still "
            "moves a point 50 m away by 9 cm, which the time offset would absorb."),
      Fixed("kTimeOffsetScanStepS", "s", kTimeOffsetScanStepS, "core/pipeline/pipeline.cc",
            "Grid step of the time offset scan that starts a round's solve near the right "
            "offset (at most solver.time_offset_range_s)."),
      Fixed("kTimeOffsetScanGateFactor", "factor", kTimeOffsetScanGateFactor,
            "core/pipeline/pipeline.cc",
            "The scan matches turn points to the planes this many times more loosely than the "
            "solve (sampling.turn_max_distance_m) ..."),
      Fixed("kTimeOffsetScanGateMinM", "m", kTimeOffsetScanGateMinM, "core/pipeline/pipeline.cc",
            "... and at least this loosely: a wrong offset moves turn points by decimetres."),
      Fixed("kTimeOffsetScanMinCostRatio", "ratio", kTimeOffsetScanMinCostRatio,
            "core/pipeline/pipeline.cc",
            "The solve starts at the scan's best offset only when that is more than one step "
            "away and its cost is below this fraction of the cost at the current offset."),
      Fixed("kOuterToleranceTimeS", "s", kOuterToleranceTimeS, "core/pipeline/pipeline.cc",
            "With outer_tolerance_deg and outer_tolerance_m: the rounds stop when the time "
            "offset changed less than this."),
      Fixed("kConvergedMaxResidualFactor", "factor", kConvergedMaxResidualFactor,
            "core/pipeline/pipeline.cc",
            "Residual rms above this many planes.distance_threshold_m: the rounds do not stop "
            "at outer_tolerance_sigma and the result is not usable (the planes do not fit)."),
      Fixed("kMaxLeverArmM", "m", kMaxLeverArmM, "core/pipeline/pipeline.cc",
            "A calibrated lever arm longer than this makes the result not usable."),
      Fixed("kTurnPointBoxMarginM", "m", kTurnPointBoxMarginM,
            "core/pipeline/pipeline_solver_input.cc",
            "A turn point joins a plane group only inside the group's points' bounding box "
            "grown by this (also for the information floor)."),
      Fixed("kStreamLineFinishLagS", "s", kStreamLineFinishLagS, "core/pipeline/pipeline_flight.cc",
            "Streaming the LiDAR, a line is finished once the reader is this far past its end; "
            "later points for it are dropped and counted (late points; none for recordings in "
            "time order)."),
      Fixed("kMaxOutlierPasses", "count", kMaxOutlierPasses,
            "core/calibration/extrinsics_solver.cc",
            "At most this many repeated solves leave out outliers (solver.outlier_rejection_sigma) "
            "after the first one."),
      Fixed("kFloorMinBeamIncidence", "cosine", kFloorMinBeamIncidence,
            "core/calibration/information_floor.cc",
            "The information floor weighs a grazing beam as if it met its plane at no more "
            "than acos(this) from the normal: it moves the point along the plane, not off it."),
      Fixed("kSacProbability", "probability", kSacProbability, "core/planes/plane_detection.cc",
            "The sample consensus stops before planes.max_iterations once it is this sure of "
            "having drawn a sample free of outliers."),
      Fixed("kCellMaxFailedFits", "count", kCellMaxFailedFits, "core/planes/plane_detection.h",
            "With local consensus (planes.consensus_cell_m > 0), a cell whose fits gave no plane "
            "this many times is not drawn from again."),
      Fixed("kAgreementLimit", "sigma", SplitTest::kAgreementLimit, "core/pipeline/pipeline.h",
            "The repeatability check (split_test) warns when the halves of the lines differ by "
            "more than this multiple of the difference's 1 sigma."),
  };
}

std::string PipelineOptionsMarkdown() {
  std::ostringstream s;
  s << "# Pipeline options\n\n"
    << "Generated by `boresight options --markdown` from the table in "
       "`core/pipeline/option_docs.cc`; a test fails when this file differs from what the "
       "code prints. Set an option with `boresight calibrate --set key=value` or in a YAML "
       "file (`--options`, sections as mappings: `planes: {distance_threshold_m: 0.05}`); "
       "`boresight calibrate ... --print-options` prints the effective options with these "
       "descriptions. The desktop app's tuning panel shows the same text as tooltips.\n\n"
    << "## Options\n\n"
    << "| key | unit | default | description |\n"
    << "|---|---|---|---|\n";
  for (const PipelineOptionDoc& d : PipelineOptionDocs()) {
    s << "| `" << d.key << "` | " << EscapeCell(d.unit) << " | `" << EscapeCell(d.default_value)
      << "` | " << EscapeCell(d.description) << " |\n";
  }
  s << "\n## Fixed thresholds (not options)\n\n"
    << "Numbers that change results but cannot be set: named constants, changed only in the "
       "code (with the tests and benchmarks/README.md).\n\n"
    << "| name | unit | value | where | description |\n"
    << "|---|---|---|---|---|\n";
  for (const PipelineOptionDoc& d : FixedThresholdDocs()) {
    s << "| `" << d.key << "` | " << EscapeCell(d.unit) << " | `" << EscapeCell(d.default_value)
      << "` | `" << d.where << "` | " << EscapeCell(d.description) << " |\n";
  }
  return s.str();
}

}  // namespace boresight

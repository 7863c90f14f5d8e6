#include "core/pipeline/pipeline.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_set>

#include "core/lidar/velodyne_packet.h"
#include "core/pipeline/pipeline_internal.h"
#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/util/version.h"

namespace boresight {

namespace detail {

const LineCloud& CloudOfLine(const std::vector<LineCloud>& clouds, int line_id) {
  for (const LineCloud& c : clouds) {
    if (c.line.id == line_id) return c;
  }
  throw Error("no cloud for flight line " + std::to_string(line_id));
}

std::map<PlaneRef, const DetectedPlane*> PlaneIndex(const std::vector<DetectedPlane>& planes) {
  std::map<PlaneRef, const DetectedPlane*> index;
  for (const DetectedPlane& p : planes) index[{p.line_id, p.plane_index}] = &p;
  return index;
}

}  // namespace detail

namespace {

using detail::BeamSplitInRound;
using detail::CloudOfLine;
using detail::FindRoundPlanes;
using detail::PlaneIndex;
using detail::Stopwatch;

// What an estimated time offset correction beyond the search range most likely means.
std::string GrossTimeOffsetMessage(double correction_s, double range_s) {
  std::ostringstream s;
  s << "the LiDAR time offset came out " << correction_s * 1000.0
    << " ms from time.lidar_time_offset_s, beyond the search range of +-" << range_s * 1000.0
    << " ms (solver.time_offset_range_s): that is not a latency but a timing error. ";
  const double whole = std::round(correction_s);
  if (std::abs(correction_s) >= 0.5 && std::abs(correction_s - whole) < 0.1) {
    s << "It is close to a whole number of seconds: check time.leap_seconds (GPS - UTC, 18 s "
         "since 2017) and whether the LiDAR stamps UTC or GPS time. ";
  } else if (std::abs(correction_s) >= 1800) {
    s << "It is close to an hour or more: check the date and hour the $GPRMC sentences give "
         "the LiDAR's 'microseconds past the hour'. ";
  } else {
    s << "Check the LiDAR's time synchronisation (PPS, NMEA) and set time.lidar_time_offset_s "
         "to the measured offset. ";
  }
  return s.str();
}

// Separations between flight lines; `flight_line_of` maps plane line ids to the flight lines
// whose clouds their point indices index (empty: line ids are flight lines). Pairs within one
// flight line are not reported. "Before" poses the points at `before_correction_s` (as
// RePoseLineCloud would; clouds without a trajectory as they are), "after" as they are posed.
// On `threads` threads (the same bits for any count).
std::vector<LinePairSeparation> Separations(const std::vector<LineCloud>& clouds,
                                            const std::vector<DetectedPlane>& planes,
                                            const AssociationResult& association,
                                            const Extrinsics& before, double before_correction_s,
                                            const Extrinsics& after,
                                            const std::vector<int>& flight_line_of, int threads) {
  auto flight_line = [&](int id) {
    return flight_line_of.empty() ? id : flight_line_of.at(static_cast<std::size_t>(id));
  };
  const auto index = PlaneIndex(planes);
  const Rigid3d b = before.ToBodyFromLidar(), a = after.ToBodyFromLidar();
  // Each group's plane in each flight line, fitted to the points of all that line's clouds,
  // georeferenced before and after: one task per group and flight line, on the threads (the
  // fits stored by task, the pairs added below in group order: the same bits for any count).
  struct Task {
    std::size_t group = 0;
    int flight_line = 0;
    std::vector<std::pair<const LineCloud*, std::vector<std::uint32_t>>> parts;  // in line order
  };
  std::vector<Task> tasks;
  for (std::size_t k = 0; k < association.groups.size(); ++k) {
    std::map<int, std::vector<std::uint32_t>> by_line;
    for (const PlaneRef& r : association.groups[k].members) {
      const DetectedPlane* p = index.at(r);
      auto& v = by_line[r.line_id];
      v.insert(v.end(), p->point_indices.begin(), p->point_indices.end());
    }
    std::map<int, std::size_t> task_of_line;
    for (auto& [line, idx] : by_line) {
      const int fl = flight_line(line);
      const auto [it, added] = task_of_line.emplace(fl, tasks.size());
      if (added) tasks.push_back({k, fl, {}});
      tasks[it->second].parts.emplace_back(&CloudOfLine(clouds, fl), std::move(idx));
    }
  }
  std::vector<std::optional<std::pair<DetectedPlane, DetectedPlane>>> fit(tasks.size());
  ForEachInParallel(tasks.size(), threads, [&](std::size_t t, std::size_t) {
    std::vector<Eigen::Vector3d> points_before, points_after;
    for (const auto& [cloud, idx] : tasks[t].parts) {
      const bool re_pose =
          cloud->trajectory != nullptr && before_correction_s != cloud->time_offset_correction_s;
      std::optional<Trajectory::Cursor> cursor;
      if (re_pose) cursor.emplace(*cloud->trajectory);
      for (std::uint32_t i : idx) {
        const PosedPoint& p = cloud->points[i];
        points_before.push_back(GeoreferencePoint(
            re_pose ? RePosedPoint(*cloud, p, before_correction_s, &*cursor) : p, b));
        points_after.push_back(GeoreferencePoint(p, a));
      }
    }
    if (points_before.size() < 3) return;
    std::vector<std::uint32_t> all(points_before.size());
    for (std::size_t n = 0; n < all.size(); ++n) all[n] = static_cast<std::uint32_t>(n);
    fit[t].emplace();
    FitPlane(points_before, all, &fit[t]->first);
    FitPlane(points_after, all, &fit[t]->second);
  });
  using Fits = std::map<int, std::pair<DetectedPlane, DetectedPlane>>;  // by flight line
  std::vector<Fits> fits_of_group(association.groups.size());
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    if (fit[t]) fits_of_group[tasks[t].group][tasks[t].flight_line] = std::move(*fit[t]);
  }
  std::map<std::pair<int, int>, LinePairSeparation> pairs;
  for (const Fits& fits : fits_of_group) {
    for (auto i = fits.begin(); i != fits.end(); ++i) {
      for (auto j = std::next(i); j != fits.end(); ++j) {  // distinct flight lines
        LinePairSeparation& s = pairs[{i->first, j->first}];
        s.line_a = i->first;
        s.line_b = j->first;
        s.mean_before_m += PlaneSeparationM(i->second.first, j->second.first);
        s.mean_after_m += PlaneSeparationM(i->second.second, j->second.second);
        ++s.shared_groups;
      }
    }
  }
  std::vector<LinePairSeparation> out;
  for (auto& [key, s] : pairs) {
    s.mean_before_m /= s.shared_groups;
    s.mean_after_m /= s.shared_groups;
    out.push_back(s);
  }
  return out;
}

}  // namespace

SamplingOptions SamplingInRound(const SamplingOptions& options, int round) {
  SamplingOptions out = options;
  if (round == 0 && options.first_round_max_points_per_plane > 0) {
    out.max_points_per_plane = options.first_round_max_points_per_plane;
  }
  return out;
}

void HoldForFirstRound(SolverOptions* options) {
  for (int i = 3; i < 6; ++i) options->fixed[i] = true;
  options->fix_time_offset = true;
  options->trajectory_correction = false;
}

CalibrationResult RunCalibrationOnClouds(std::vector<LineCloud> clouds, const Extrinsics& initial,
                                         const PipelineOptions& options,
                                         const ManualAssociations& manual,
                                         CalibrationObserver* observer,
                                         std::vector<LineCloud> turn_clouds) {
  options.Check();
  CheckInitialExtrinsics(initial, "initial extrinsics");
  CalibrationResult result;
  result.options = options;
  result.initial = initial;
  result.estimate = initial;
  const double manifest_offset_s = clouds.empty() ? 0.0 : clouds.front().lidar_time_offset_s;
  for (const LineCloud& c : clouds) {
    Require(c.lidar_time_offset_s == manifest_offset_s,
            "the line clouds were made with different LiDAR time offsets");
  }
  result.initial_lidar_time_offset_s = result.lidar_time_offset_s = manifest_offset_s;
  // Poses the clouds at a time offset correction (the same for all).
  // Each cloud on its own thread (line_cloud.threads; the same bits for any count).
  auto re_pose = [&clouds, &turn_clouds, &options](double correction_s) {
    ForEachInParallel(
        clouds.size() + turn_clouds.size(), options.line_cloud.threads,
        [&](std::size_t k, std::size_t) {
          RePoseLineCloud(k < clouds.size() ? &clouds[k] : &turn_clouds[k - clouds.size()],
                          correction_s);
        },
        kMaxPosingThreads);
  };
  re_pose(0.0);
  result.software_version = VersionString();
  for (const LineCloud& c : clouds) result.lines.push_back(c.line);
  std::size_t usable_lines = 0;
  for (const LineCloud& c : clouds) usable_lines += c.points.empty() ? 0 : 1;
  if (usable_lines < 2) {
    result.message = "fewer than two flight lines with points (" + std::to_string(usable_lines) +
                     "): nothing to compare planes across";
    return result;
  }
  const double turn_gate_m = options.sampling.turn_max_distance_m > 0
                                 ? options.sampling.turn_max_distance_m
                                 : options.planes.distance_threshold_m;
  Extrinsics current = initial;
  double current_dt = 0.0;  // time offset correction, s
  ManualAssociations current_manual = manual;
  RoundPlanes last;                   // the planes of the last solved round
  SolverInput last_input;             // ... and its solve's input
  SolverOptions last_solver_options;  // ... and options
  double detect_s = 0, associate_s = 0, solve_s = 0;
  // The noise a record shares among its points (solver.record_noise_weighting), the same every
  // round.
  const RecordNoise record_noise =
      RecordNoiseOf(options.floor_noise, options.solver,
                    clouds.empty() ? nullptr : clouds.front().trajectory.get());
  for (int round = 0; round < options.max_outer_iterations; ++round) {
    if (observer != nullptr && observer->IsCancelRequested()) throw Cancelled{};
    re_pose(current_dt);
    // From the third round on, the last round's planes are refitted when their points still
    // fit them as well (PipelineOptions::refit_max_rms_growth_m).
    std::optional<RoundPlanes> refitted;
    if (round >= 2 && options.refit_max_rms_growth_m > 0 && !last.beam_split &&
        !BeamSplitInRound(options, round, manual.empty())) {
      refitted =
          RefitRoundPlanes(clouds, last, current, options.refit_max_rms_growth_m, current_manual);
    }
    RoundPlanes found =
        refitted ? std::move(*refitted)
                 : FindRoundPlanes(clouds, current, options, round, manual.empty(), &current_manual,
                                   round > 0 ? &last.planes : nullptr, observer);
    detect_s += found.detect_seconds;
    associate_s += found.associate_seconds;
    const std::vector<DetectedPlane>& planes = found.planes;
    const AssociationResult& association = found.association;
    if (association.groups.empty()) {
      if (round == 0) {
        result.message = "no plane was seen in two or more flight lines (" +
                         std::to_string(planes.size()) +
                         " planes detected): nothing to calibrate on";
        return result;
      }
      break;  // keep the previous round's solve
    }
    Stopwatch solve_watch;
    if (observer != nullptr)
      observer->Update("solving (round " + std::to_string(round + 1) + ")", -1);
    const SolverIterationCallback callback = [&](const SolverIteration& it) {
      if (observer == nullptr) return true;
      observer->OnSolverIteration(round, it);
      return !observer->IsCancelRequested();
    };
    // The time offset, the trajectory correction and the turns' points join once the angles
    // have settled: a tenth of a degree still moves a point 50 m away by 9 cm, which the time
    // offset would absorb (it ran to 0.9 s on `realistic` seed 1) and which would match the
    // turns' points to the planes wrongly.
    const bool angles_settled =
        round > 0 && result.history.back().max_angle_change_deg <= kSettledMaxAngleChangeDeg;
    SolverOptions solver_options = options.solver;
    solver_options.record_noise = record_noise;
    if (!angles_settled) {
      solver_options.fix_time_offset = true;
      solver_options.trajectory_correction = false;
    }
    if (!solver_options.has_stabilizing_center) {
      solver_options.has_stabilizing_center = true;
      solver_options.stabilizing_center = initial;
    }
    if (round == 0) {
      // The first round's planes come from wide thresholds and angles degrees off (a degree
      // moves a point 50 m away by almost a metre): it solves the angles alone; the later
      // rounds add the lever arm, the time offset and the trajectory correction, whose
      // centimetre effects need good planes (solving them here let lever arm z run to 1.7 m
      // on `realistic`, seed 1, and the next round start from there).
      HoldForFirstRound(&solver_options);
    }
    const bool time_free = angles_settled && !solver_options.fix_time_offset && !clouds.empty() &&
                           clouds.front().trajectory != nullptr;
    double scanned_dt = std::numeric_limits<double>::quiet_NaN();
    const double round_start_dt = current_dt;
    // The scan's input, reused for the solve when the scan leaves the offset where it was
    // (the same line points; the turns' matches narrowed to the solve's gate).
    std::optional<SolverInput> scan_input;
    std::size_t scan_line_points = 0;
    detail::TurnMatches scan_matches;
    if (time_free) {
      // The turns' points are matched to the planes at the current offset, and a wrong offset
      // moves them by decimetres (26 m/s at 50 m in a 30 deg/s turn: 13 cm for 5 ms): the
      // points that fit are those that agree with it, and the solve would creep towards the
      // truth over many rounds. A scan over the whole search range with points matched
      // loosely starts it near the truth.
      SolverInput loose = MakeSolverInput(clouds, planes, association, current, options.sampling,
                                          found.FlightLineMap(), options.planes.threads);
      scan_line_points = loose.points.size();
      scan_matches = detail::MatchTurnPoints(
          turn_clouds, current, options.sampling,
          std::max(kTimeOffsetScanGateFactor * turn_gate_m, kTimeOffsetScanGateMinM), loose,
          options.planes.threads);
      detail::AddMatchedTurnPoints(turn_clouds, scan_matches, options.sampling, &loose,
                                   options.planes.threads);
      const TimeOffsetScan scan = ScanTimeOffset(
          loose.points, loose.initial_planes, current, current_dt,
          options.solver.time_offset_range_s,
          std::min(kTimeOffsetScanStepS, options.solver.time_offset_range_s), turn_gate_m);
      if (std::abs(scan.time_offset_s - current_dt) > kTimeOffsetScanStepS &&
          scan.cost < kTimeOffsetScanMinCostRatio * scan.cost_at_centre) {
        current_dt = scan.time_offset_s;
        scanned_dt = current_dt;
        re_pose(current_dt);
      } else if (scan_matches.max_distance_m >= turn_gate_m) {
        // Not re-posed, and from round 1 on the sampling is the same (SamplingInRound).
        loose.points.resize(scan_line_points);
        scan_input = std::move(loose);
      }
    }
    const bool reuse_scan_input = scan_input.has_value();
    SolverInput input = reuse_scan_input
                            ? std::move(*scan_input)
                            : MakeSolverInput(clouds, planes, association, current,
                                              SamplingInRound(options.sampling, round),
                                              found.FlightLineMap(), options.planes.threads);
    std::size_t turn_points = 0;
    if (reuse_scan_input) {
      turn_points = detail::AddMatchedTurnPoints(turn_clouds, scan_matches.Within(turn_gate_m),
                                                 options.sampling, &input, options.planes.threads);
      scan_matches = detail::TurnMatches{};  // its memory is the solve's
    } else if (angles_settled) {
      turn_points = AddTurnPoints(turn_clouds, current, options.sampling, turn_gate_m, &input,
                                  options.planes.threads);
    }
    SolverResult solve = SolveExtrinsics(input.points, input.initial_planes, current,
                                         solver_options, callback, current_dt);
    solve_s += solve_watch.Seconds();
    if (solve.cancelled) throw Cancelled{};
    if (!std::isfinite(solve.final_cost)) {
      result.message = solve.message;
      return result;
    }
    // Converged relative to the uncertainty (see PipelineOptions::outer_tolerance_sigma).
    bool within_sigma = round > 0 && options.outer_tolerance_sigma > 0 &&
                        solve.residuals_after.rms_m <=
                            kConvergedMaxResidualFactor * options.planes.distance_threshold_m;
    if (within_sigma) {
      const auto sigma = solve.Sigma();
      for (int i = 0; i < 6; ++i) {
        const double change = std::abs(solve.estimate[i] - current[i]);
        if (!options.solver.fixed[i] && !(change <= options.outer_tolerance_sigma * sigma[i])) {
          within_sigma = false;
        }
      }
      const double dt_change = std::abs(solve.time_offset_s - round_start_dt);
      if (solve.time_offset_estimated &&
          !(dt_change <= options.outer_tolerance_sigma * sigma[kTimeOffsetIndex])) {
        within_sigma = false;
      }
    }
    OuterIteration outer;
    outer.index = round;
    outer.estimate = solve.estimate;
    outer.cost = solve.final_cost;
    outer.solver_iterations = static_cast<int>(solve.iterations.size());
    outer.planes_detected = planes.size();
    outer.planes_refitted = found.refitted;
    outer.groups = association.groups.size();
    outer.points_used = solve.point_count;
    outer.turn_points_used = turn_points;
    outer.residuals = solve.residuals_after;
    outer.lidar_time_offset_s = manifest_offset_s + solve.time_offset_s;
    outer.time_offset_change_s = std::abs(solve.time_offset_s - round_start_dt);
    outer.scanned_lidar_time_offset_s = manifest_offset_s + scanned_dt;
    for (int i = 0; i < 6; ++i) {
      const double change = std::abs(solve.estimate[i] - current[i]);
      if (i < 3) {
        outer.max_angle_change_deg = std::max(outer.max_angle_change_deg, change);
      } else {
        outer.max_lever_change_m = std::max(outer.max_lever_change_m, change);
      }
    }
    result.history.push_back(outer);
    if (observer != nullptr) observer->OnOuterIteration(outer);
    current = solve.estimate;
    current_dt = solve.time_offset_s;
    result.solve = std::move(solve);
    last = std::move(found);
    last.detections.clear();  // the planes are kept in last.planes
    last_input = std::move(input);
    last_solver_options = solver_options;
    // A round that held back the time offset or the turns' points, when there are some, is
    // not the last one.
    const bool time_estimable =
        !options.solver.fix_time_offset && !clouds.empty() && clouds.front().trajectory != nullptr;
    const bool turns_pending =
        !angles_settled &&
        ((options.sampling.turn_points && !turn_clouds.empty()) || time_estimable) &&
        round + 1 < options.max_outer_iterations;
    if (!turns_pending &&
        (within_sigma || (outer.max_angle_change_deg < options.outer_tolerance_deg &&
                          outer.max_lever_change_m < options.outer_tolerance_m &&
                          outer.time_offset_change_s < kOuterToleranceTimeS))) {
      break;
    }
  }
  result.estimate = current;
  result.lidar_time_offset_s = manifest_offset_s + current_dt;
  result.usable = result.solve.usable;
  result.message = result.usable ? result.solve.message : "solver failed: " + result.solve.message;
  // A solve whose angles are far from determined (1 sigma > 10x the limit), or that lands far
  // from any plausible mounting, is
  // no calibration (it would look like one).
  if (result.usable) {
    std::string why;
    for (int i = 0; i < 3; ++i) {
      const ParameterVerdict& v = result.solve.observability.parameters[i];
      if (!options.solver.fixed[i] && !v.determined &&
          !(v.sigma <= 10.0 * options.solver.max_sigma_angle_deg)) {
        why += result.solve.observability.parameters[i].advice + " ";
      }
    }
    const double lever = std::sqrt(current.x_m * current.x_m + current.y_m * current.y_m +
                                   current.z_m * current.z_m);
    if (lever > kMaxLeverArmM) {
      why += "the lever arm came out " + std::to_string(lever) + " m long. ";
    }
    if (result.solve.time_offset_estimated &&
        !(std::abs(current_dt) <= options.solver.time_offset_range_s)) {
      why += GrossTimeOffsetMessage(current_dt, options.solver.time_offset_range_s) + " ";
    }
    if (result.solve.residuals_after.rms_m >
        kConvergedMaxResidualFactor * options.planes.distance_threshold_m) {
      why += "the point-to-plane residuals stay large (rms " +
             std::to_string(result.solve.residuals_after.rms_m) + " m). ";
    }
    if (!why.empty()) {
      result.usable = false;
      result.message = "the solve did not converge to a trustworthy calibration: " + why;
    }
  }
  double floor_s = -1;
  if (options.information_floor && !result.solve.planes.empty()) {
    if (observer != nullptr) observer->Update("information floor", -1);
    Stopwatch floor_watch;
    std::array<bool, kSolverParameterCount> fixed = options.solver.AllFixed();
    fixed[kTimeOffsetIndex] = !result.solve.time_offset_estimated;
    result.information_floor = EstimateInformationFloor(
        clouds, turn_clouds, last.planes, last.association, last.FlightLineMap(), last_input,
        result.solve.planes, current, fixed, turn_gate_m,
        WithSlowInsError(options.floor_noise, options.solver), options.planes.threads);
    floor_s = floor_watch.Seconds();
    if (observer != nullptr) observer->Update("reporting", -1);
  }
  double split_s = -1;
  if (options.split_test && result.usable) {
    if (observer != nullptr) observer->Update("split test (the lines' halves solved apart)", -1);
    Stopwatch split_watch;
    result.split_test = RunSplitTest(last_input.points, result.solve, last_solver_options);
    split_s = split_watch.Seconds();
    if (observer != nullptr) observer->Update("reporting", -1);
  }
  Stopwatch report_watch;
  // Before: the initial extrinsics at the manifest's time offset; after: the calibrated ones at
  // the calibrated offset (the clouds are posed at it now).
  result.line_pairs = Separations(clouds, last.planes, last.association, initial, 0.0, current,
                                  last.FlightLineMap(), options.planes.threads);
  result.timings.push_back({"detect planes", detect_s});
  result.timings.push_back({"associate", associate_s});
  result.timings.push_back({"solve", solve_s});
  if (floor_s >= 0) result.timings.push_back({"information floor", floor_s});
  if (split_s >= 0) result.timings.push_back({"split test", split_s});
  result.timings.push_back({"report", report_watch.Seconds()});
  return result;
}

}  // namespace boresight

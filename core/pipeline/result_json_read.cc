#include <charconv>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/pipeline/json_fields.h"
#include "core/pipeline/result_json.h"
#include "core/util/error.h"

namespace boresight {

namespace {

using json_fields::Reader;
using json_fields::ReadIteration;
using nlohmann::json;

TrajectoryCorrection ReadTrajectory(const Reader& o) {
  TrajectoryCorrection t;
  t.knot_times_s = o.DoubleList("knot_times_s");
  t.knot_sigma_m = o.DoubleList("knot_sigma_m");
  for (const json& c : o.Array("knot_offsets_m"))
    t.knot_offsets_m.push_back(o.Numbers<3>(c, "knot_offsets_m"));
  if (t.knot_offsets_m.size() != t.knot_times_s.size() ||
      t.knot_sigma_m.size() != t.knot_times_s.size())
    o.Fail("knot_offsets_m", "and knot_sigma_m need one entry per knot time");
  if (o.Has("knot_attitude_deg")) {
    for (const json& a : o.Array("knot_attitude_deg"))
      t.knot_attitude_deg.push_back(o.Numbers<3>(a, "knot_attitude_deg"));
    if (t.knot_attitude_deg.size() != t.knot_times_s.size())
      o.Fail("knot_attitude_deg", "needs one entry per knot time");
  }
  o.ForEach("lines", [&](const Reader& l) {
    TrajectoryCorrection::Line line;
    line.line_id = l.Int("line");
    line.mean_m = l.Numbers<3>(l.Value("mean_m"), "mean_m");
    line.max_m = l.Double("max_m");
    line.sigma_m = l.Double("sigma_m");
    if (l.Has("mean_attitude_deg"))
      line.mean_attitude_deg = l.Numbers<3>(l.Value("mean_attitude_deg"), "mean_attitude_deg");
    t.lines.push_back(line);
  });
  return t;
}

SolverResult ReadSolve(const Reader& o) {
  SolverResult s;
  s.converged = o.Bool("converged");
  s.cancelled = o.Bool("cancelled");
  s.usable = o.Bool("usable");
  s.message = o.String("message");
  s.initial = o.SixOf("initial");
  s.estimate = o.SixOf("estimate");
  if (o.Has("time_offset_s")) {  // since the time offset is estimated
    s.initial_time_offset_s = o.Double("initial_time_offset_s");
    s.time_offset_s = o.Double("time_offset_s");
    s.time_offset_estimated = o.Bool("time_offset_estimated");
  }
  for (const json& p : o.Array("planes")) s.planes.push_back(o.Numbers<4>(p, "planes"));
  if (o.Has("trajectory_correction"))
    s.trajectory = ReadTrajectory(o.Object("trajectory_correction"));
  o.ForEach("iterations", [&](const Reader& it) { s.iterations.push_back(ReadIteration(it)); });
  s.initial_cost = o.Double("initial_cost");
  s.final_cost = o.Double("final_cost");
  s.sigma0_m = o.Double("sigma0_m");
  s.point_count = o.Size("point_count");
  s.group_count = o.Size("group_count");
  if (o.Has("outliers_rejected")) s.outliers_rejected = o.Size("outliers_rejected");
  if (o.Has("outlier_limit_m")) s.outlier_limit_m = o.Double("outlier_limit_m");
  s.residuals_before = o.Stats("residuals_before");
  s.residuals_after = o.Stats("residuals_after");
  o.Matrix("covariance", &s.covariance);
  o.Matrix("correlation", &s.correlation);
  const Reader obs = o.Object("observability");
  const json& parameters = obs.Array("parameters");
  if (parameters.size() != 6 && parameters.size() != kSolverParameterCount)
    obs.Fail("parameters", "needs " + std::to_string(kSolverParameterCount) + " items");
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const Reader p = obs.Item(parameters, "parameters", i);
    ParameterVerdict& v = s.observability.parameters[i];
    v.determined = p.Bool("determined");
    v.sigma = p.Double("sigma");
    v.variance_inflation = p.Double("variance_inflation");
    v.most_correlated_with = p.Int("most_correlated_with");
    if (v.most_correlated_with < -1 || v.most_correlated_with >= kSolverParameterCount)
      p.Fail("most_correlated_with", "is not a parameter index");
    v.correlation = p.Double("correlation");
    v.advice = p.String("advice");
    if (p.Has("trajectory_inflation")) {  // since the INS trajectory's share is reported
      v.trajectory_inflation = p.Double("trajectory_inflation");
      v.trajectory_note = p.String("trajectory_note");
    }
  }
  obs.Matrix("normal_eigenvalues", &s.observability.normal_eigenvalues);
  obs.Matrix("normal_eigenvectors", &s.observability.normal_eigenvectors);
  s.observability.condition_number = obs.Double("condition_number");
  return s;
}

InformationFloorEstimate ReadFloor(const Reader& f) {
  InformationFloorEstimate floor;
  floor.computed = true;
  const json& sigma = f.Value("sigma");
  if (sigma.is_array()) {  // version 2 sessions: the seven in parameter order
    if (sigma.size() != kSolverParameterCount)
      f.Fail("sigma", "needs " + std::to_string(kSolverParameterCount) + " numbers");
    for (int i = 0; i < kSolverParameterCount; ++i)
      floor.sigma(i) = f.DoubleOf(sigma[static_cast<std::size_t>(i)], "sigma");
  } else {
    const Reader s = f.Object("sigma");
    for (int i = 0; i < kSolverParameterCount; ++i)
      floor.sigma(i) = s.Double(SolverParameterName(i));
  }
  floor.points = f.Size("points");
  floor.records = f.Size("records");
  if (f.Has("noise")) {
    const Reader n = f.Object("noise");
    floor.noise.range_sigma_m = n.Double("range_sigma_m");
    floor.noise.ins_sigma_horizontal_m = n.Double("ins_sigma_horizontal_m");
    floor.noise.ins_sigma_vertical_m = n.Double("ins_sigma_vertical_m");
    floor.noise.ins_sigma_roll_pitch_deg = n.Double("ins_sigma_roll_pitch_deg");
    floor.noise.ins_sigma_heading_deg = n.Double("ins_sigma_heading_deg");
    if (n.Has("slow_position_sigma_m")) {  // written since the floor holds the slow INS error
      floor.noise.slow_position_sigma_m = n.Double("slow_position_sigma_m");
      floor.noise.slow_roll_pitch_sigma_deg = n.Double("slow_roll_pitch_sigma_deg");
      floor.noise.slow_heading_sigma_deg = n.Double("slow_heading_sigma_deg");
      floor.noise.slow_correlation_time_s = n.Double("slow_correlation_time_s");
    }
  } else {
    floor.noise.range_sigma_m = f.Double("range_sigma_m");
  }
  return floor;
}

}  // namespace

CalibrationResult CalibrationResultFromJson(const std::string& text, const std::string& source,
                                            const std::string& key_path) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(FileErrorMessage(source, std::string("is not valid JSON: ") + e.what()));
  }
  if (!root.is_object()) throw Error(FileErrorMessage(source, "is not a JSON object"));
  const Reader o(root, source, key_path);
  if (o.Has("boresight_result") && o.Int("boresight_result") > kResultJsonVersion) {
    o.Fail("boresight_result", "is a newer version than this boresight reads (" +
                                   std::to_string(kResultJsonVersion) + "); update boresight");
  }
  CalibrationResult r;
  r.usable = o.Bool("usable");
  r.message = o.String("message");
  r.flight_name = o.String("flight", "flight_name");
  r.software_version = o.String("software_version");
  r.initial = o.SixOf("initial_body_from_lidar", "initial");
  r.estimate = o.SixOf("body_from_lidar", "estimate");
  if (o.Has("lidar_time_offset_s")) {
    r.initial_lidar_time_offset_s = o.Double("initial_lidar_time_offset_s");
    r.lidar_time_offset_s = o.Double("lidar_time_offset_s");
    if (o.Has("lidar_clock_check")) r.lidar_clock_check = o.String("lidar_clock_check");
  }
  r.solve = ReadSolve(o.Object("solve"));
  if (o.Has("information_floor")) r.information_floor = ReadFloor(o.Object("information_floor"));
  if (o.Has("split_test")) {
    const Reader t = o.Object("split_test");
    SplitTest& split = r.split_test;
    split.computed = t.Bool("computed");
    split.message = t.String("message");
    split.points_first = t.Size("points_first");
    split.points_second = t.Size("points_second");
    split.worst_parameter = t.Int("worst_parameter");
    if (split.worst_parameter < -1 || split.worst_parameter >= kSolverParameterCount)
      t.Fail("worst_parameter", "is not a parameter index");
    split.worst_ratio = t.Double("worst_ratio");
    const std::pair<const char*, ParameterVector*> vectors[] = {
        {"first_half", &split.first_half},   {"second_half", &split.second_half},
        {"sigma_first", &split.sigma_first}, {"sigma_second", &split.sigma_second},
        {"difference", &split.difference},   {"ratio", &split.ratio}};
    for (const auto& [name, v] : vectors) {
      const std::vector<double> values = t.DoubleList(name);
      if (values.size() != kSolverParameterCount)
        t.Fail(name, "needs " + std::to_string(kSolverParameterCount) + " numbers");
      for (int i = 0; i < kSolverParameterCount; ++i) (*v)(i) = values[static_cast<std::size_t>(i)];
    }
  }
  o.ForEach("history", [&](const Reader& h) {
    OuterIteration outer;
    outer.index = h.Int("round", "index");
    outer.estimate = h.SixOf("body_from_lidar", "estimate");
    outer.cost = h.Double("cost");
    outer.solver_iterations = h.Int("solver_iterations");
    outer.planes_detected = h.Size("planes_detected");
    if (h.Has("planes_refitted")) outer.planes_refitted = h.Bool("planes_refitted");
    outer.groups = h.Size("groups");
    outer.points_used = h.Size("points", "points_used");
    outer.residuals = h.Stats("residuals_m", "residuals");
    outer.max_angle_change_deg = h.Double("max_angle_change_deg");
    outer.max_lever_change_m = h.Double("max_lever_change_m");
    if (h.Has("lidar_time_offset_s")) {
      outer.lidar_time_offset_s = h.Double("lidar_time_offset_s");
      outer.time_offset_change_s = h.Double("time_offset_change_s");
      outer.turn_points_used = h.Size("turn_points", "turn_points_used");
    }
    if (h.Has("scanned_lidar_time_offset_s"))
      outer.scanned_lidar_time_offset_s = h.Double("scanned_lidar_time_offset_s");
    r.history.push_back(outer);
  });
  o.ForEach("lines", [&](const Reader& l) {
    FlightLine line;
    line.id = l.Int("id");
    line.begin_time_gps_sow = l.Double("begin_time_gps_sow");
    line.end_time_gps_sow = l.Double("end_time_gps_sow");
    line.heading_deg = l.Double("heading_deg");
    line.height_m = l.Double("height_m");
    line.mean_speed_mps = l.Double("mean_speed_mps");
    line.length_m = l.Double("length_m");
    line.record_count = l.Size("record_count");
    line.point_count = l.Size("point_count");
    r.lines.push_back(line);
  });
  o.ForEach("line_pairs", [&](const Reader& p) {
    LinePairSeparation s;
    s.line_a = p.Int("line_a");
    s.line_b = p.Int("line_b");
    s.shared_groups = p.Int("shared_groups");
    s.mean_before_m = p.Double("separation_before_m", "mean_before_m");
    s.mean_after_m = p.Double("separation_after_m", "mean_after_m");
    r.line_pairs.push_back(s);
  });
  o.ForEach("inputs", [&](const Reader& f) {
    r.inputs.push_back(
        {f.String("role"), f.String("path"), f.Count("size_bytes"), f.String("sha256")});
  });
  o.ForEach("timings", [&](const Reader& t) {
    StageTiming timing{t.String("stage"), t.Double("seconds")};
    if (t.Has("peak_rss_bytes")) timing.peak_rss_bytes = t.Count("peak_rss_bytes");
    r.timings.push_back(timing);
  });
  if (o.Has("line_clouds")) {
    const Reader c = o.Object("line_clouds");
    r.line_clouds.raw_points = c.Count("raw_points");
    r.line_clouds.kept_points = c.Count("kept_points");
    r.line_clouds.bytes = c.Count("bytes");
    r.line_clouds.build_peak_bytes = c.Count("build_peak_bytes");
    r.line_clouds.late_points = c.Count("late_points");
  }
  r.options = o.Options("options");
  return r;
}

}  // namespace boresight

#include <charconv>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/pipeline/json_fields.h"
#include "core/pipeline/result_json.h"
#include "core/util/error.h"

namespace boresight {

namespace json_fields {

json Num(double v) {
  if (std::isfinite(v)) return v;
  if (std::isnan(v)) return "nan";
  return v > 0 ? "inf" : "-inf";
}

json Six(const Extrinsics& e) {
  json o = json::object();
  for (int i = 0; i < 6; ++i) o[Extrinsics::ParameterName(i)] = Num(e[i]);
  return o;
}

json Iteration(const SolverIteration& it) {
  return {{"iteration", it.iteration},          {"cost", Num(it.cost)},
          {"cost_change", Num(it.cost_change)}, {"gradient_norm", Num(it.gradient_norm)},
          {"step_norm", Num(it.step_norm)},     {"step_successful", it.step_successful},
          {"estimate", Six(it.estimate)},       {"time_offset_s", Num(it.time_offset_s)}};
}

json Options(const PipelineOptions& options) {
  json o = json::object();
  for (const std::string& key : PipelineOptionKeys()) o[key] = GetPipelineOption(options, key);
  return o;
}

}  // namespace json_fields

namespace {

using json_fields::Iteration;
using json_fields::Num;
using json_fields::Six;
using nlohmann::json;

template <typename Matrix>
json Rows(const Matrix& m) {
  json rows = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(Num(m(r, c)));
    rows.push_back(row);
  }
  return rows;
}

json Stats(const ResidualStatistics& s) {
  return {{"count", s.count},    {"rms_m", Num(s.rms_m)},       {"q0_m", Num(s.q0_m)},
          {"q1_m", Num(s.q1_m)}, {"median_m", Num(s.median_m)}, {"q3_m", Num(s.q3_m)},
          {"q4_m", Num(s.q4_m)}};
}

json Trajectory(const TrajectoryCorrection& t) {
  json o = {{"knot_times_s", json::array()},
            {"knot_offsets_m", json::array()},
            {"knot_sigma_m", json::array()},
            {"lines", json::array()}};
  for (double v : t.knot_times_s) o["knot_times_s"].push_back(Num(v));
  for (const Eigen::Vector3d& c : t.knot_offsets_m)
    o["knot_offsets_m"].push_back({Num(c.x()), Num(c.y()), Num(c.z())});
  for (double v : t.knot_sigma_m) o["knot_sigma_m"].push_back(Num(v));
  if (!t.knot_attitude_deg.empty()) {
    o["knot_attitude_deg"] = json::array();
    for (const Eigen::Vector3d& a : t.knot_attitude_deg)
      o["knot_attitude_deg"].push_back({Num(a.x()), Num(a.y()), Num(a.z())});
  }
  for (const TrajectoryCorrection::Line& l : t.lines) {
    json line = {{"line", l.line_id},
                 {"mean_m", {Num(l.mean_m.x()), Num(l.mean_m.y()), Num(l.mean_m.z())}},
                 {"max_m", Num(l.max_m)},
                 {"sigma_m", Num(l.sigma_m)}};
    if (!t.knot_attitude_deg.empty()) {
      const Eigen::Vector3d& a = l.mean_attitude_deg;
      line["mean_attitude_deg"] = {Num(a.x()), Num(a.y()), Num(a.z())};
    }
    o["lines"].push_back(line);
  }
  return o;
}

json Solve(const SolverResult& s) {
  json o;
  o["converged"] = s.converged;
  o["cancelled"] = s.cancelled;
  o["usable"] = s.usable;
  o["message"] = s.message;
  o["initial"] = Six(s.initial);
  o["estimate"] = Six(s.estimate);
  o["initial_time_offset_s"] = Num(s.initial_time_offset_s);
  o["time_offset_s"] = Num(s.time_offset_s);
  o["time_offset_estimated"] = s.time_offset_estimated;
  o["planes"] = json::array();
  for (const Eigen::Vector4d& p : s.planes)
    o["planes"].push_back({Num(p[0]), Num(p[1]), Num(p[2]), Num(p[3])});
  o["trajectory_correction"] = Trajectory(s.trajectory);
  o["iterations"] = json::array();
  for (const SolverIteration& it : s.iterations) o["iterations"].push_back(Iteration(it));
  o["initial_cost"] = Num(s.initial_cost);
  o["final_cost"] = Num(s.final_cost);
  o["sigma0_m"] = Num(s.sigma0_m);
  o["point_count"] = s.point_count;
  o["group_count"] = s.group_count;
  o["outliers_rejected"] = s.outliers_rejected;
  o["outlier_limit_m"] = Num(s.outlier_limit_m);
  o["residuals_before"] = Stats(s.residuals_before);
  o["residuals_after"] = Stats(s.residuals_after);
  o["covariance"] = Rows(s.covariance);
  o["correlation"] = Rows(s.correlation);
  json parameters = json::array();
  for (const ParameterVerdict& v : s.observability.parameters) {
    parameters.push_back({{"determined", v.determined},
                          {"sigma", Num(v.sigma)},
                          {"variance_inflation", Num(v.variance_inflation)},
                          {"trajectory_inflation", Num(v.trajectory_inflation)},
                          {"most_correlated_with", v.most_correlated_with},
                          {"correlation", Num(v.correlation)},
                          {"advice", v.advice},
                          {"trajectory_note", v.trajectory_note}});
  }
  o["observability"] = {{"parameters", parameters},
                        {"normal_eigenvalues", Rows(s.observability.normal_eigenvalues)},
                        {"normal_eigenvectors", Rows(s.observability.normal_eigenvectors)},
                        {"condition_number", Num(s.observability.condition_number)}};
  return o;
}

}  // namespace

std::string CalibrationResultToJson(const CalibrationResult& r) {
  json o;
  o["boresight_result"] = kResultJsonVersion;
  o["usable"] = r.usable;
  o["message"] = r.message;
  o["flight"] = r.flight_name;
  o["software_version"] = r.software_version;
  o["initial_body_from_lidar"] = Six(r.initial);
  o["body_from_lidar"] = Six(r.estimate);
  o["initial_lidar_time_offset_s"] = Num(r.initial_lidar_time_offset_s);
  o["lidar_time_offset_s"] = Num(r.lidar_time_offset_s);
  if (!r.lidar_clock_check.empty()) o["lidar_clock_check"] = r.lidar_clock_check;
  o["solve"] = Solve(r.solve);
  if (r.information_floor.computed) {
    const InformationFloorEstimate& f = r.information_floor;
    json sigma = json::object();
    for (int i = 0; i < kSolverParameterCount; ++i) sigma[SolverParameterName(i)] = Num(f.sigma(i));
    o["information_floor"] = {
        {"sigma", sigma},
        {"points", f.points},
        {"records", f.records},
        {"noise",
         {{"range_sigma_m", Num(f.noise.range_sigma_m)},
          {"ins_sigma_horizontal_m", Num(f.noise.ins_sigma_horizontal_m)},
          {"ins_sigma_vertical_m", Num(f.noise.ins_sigma_vertical_m)},
          {"ins_sigma_roll_pitch_deg", Num(f.noise.ins_sigma_roll_pitch_deg)},
          {"ins_sigma_heading_deg", Num(f.noise.ins_sigma_heading_deg)},
          {"slow_position_sigma_m", Num(f.noise.slow_position_sigma_m)},
          {"slow_roll_pitch_sigma_deg", Num(f.noise.slow_roll_pitch_sigma_deg)},
          {"slow_heading_sigma_deg", Num(f.noise.slow_heading_sigma_deg)},
          {"slow_correlation_time_s", Num(f.noise.slow_correlation_time_s)}}}};
  }
  {
    const SplitTest& t = r.split_test;
    json split = {{"computed", t.computed},
                  {"message", t.message},
                  {"points_first", t.points_first},
                  {"points_second", t.points_second},
                  {"worst_parameter", t.worst_parameter},
                  {"worst_ratio", Num(t.worst_ratio)}};
    const std::pair<const char*, const ParameterVector*> vectors[] = {
        {"first_half", &t.first_half},   {"second_half", &t.second_half},
        {"sigma_first", &t.sigma_first}, {"sigma_second", &t.sigma_second},
        {"difference", &t.difference},   {"ratio", &t.ratio}};
    for (const auto& [name, v] : vectors) {
      split[name] = json::array();
      for (int i = 0; i < kSolverParameterCount; ++i) split[name].push_back(Num((*v)(i)));
    }
    o["split_test"] = split;
  }
  o["history"] = json::array();
  for (const OuterIteration& h : r.history) {
    o["history"].push_back({{"round", h.index},
                            {"body_from_lidar", Six(h.estimate)},
                            {"lidar_time_offset_s", Num(h.lidar_time_offset_s)},
                            {"cost", Num(h.cost)},
                            {"solver_iterations", h.solver_iterations},
                            {"planes_detected", h.planes_detected},
                            {"planes_refitted", h.planes_refitted},
                            {"groups", h.groups},
                            {"points", h.points_used},
                            {"turn_points", h.turn_points_used},
                            {"residuals_m", Stats(h.residuals)},
                            {"max_angle_change_deg", Num(h.max_angle_change_deg)},
                            {"max_lever_change_m", Num(h.max_lever_change_m)},
                            {"time_offset_change_s", Num(h.time_offset_change_s)},
                            {"scanned_lidar_time_offset_s", Num(h.scanned_lidar_time_offset_s)}});
  }
  o["lines"] = json::array();
  for (const FlightLine& l : r.lines) {
    o["lines"].push_back({{"id", l.id},
                          {"begin_time_gps_sow", Num(l.begin_time_gps_sow)},
                          {"end_time_gps_sow", Num(l.end_time_gps_sow)},
                          {"heading_deg", Num(l.heading_deg)},
                          {"height_m", Num(l.height_m)},
                          {"mean_speed_mps", Num(l.mean_speed_mps)},
                          {"length_m", Num(l.length_m)},
                          {"record_count", l.record_count},
                          {"point_count", l.point_count}});
  }
  o["line_pairs"] = json::array();
  for (const LinePairSeparation& p : r.line_pairs) {
    o["line_pairs"].push_back({{"line_a", p.line_a},
                               {"line_b", p.line_b},
                               {"shared_groups", p.shared_groups},
                               {"separation_before_m", Num(p.mean_before_m)},
                               {"separation_after_m", Num(p.mean_after_m)}});
  }
  o["inputs"] = json::array();
  for (const InputFile& f : r.inputs) {
    o["inputs"].push_back(
        {{"role", f.role}, {"path", f.path}, {"size_bytes", f.size_bytes}, {"sha256", f.sha256}});
  }
  o["timings"] = json::array();
  for (const StageTiming& t : r.timings) {
    o["timings"].push_back(
        {{"stage", t.stage}, {"seconds", Num(t.seconds)}, {"peak_rss_bytes", t.peak_rss_bytes}});
  }
  const LineCloudSummary& c = r.line_clouds;
  o["line_clouds"] = {{"raw_points", c.raw_points},
                      {"kept_points", c.kept_points},
                      {"bytes", c.bytes},
                      {"build_peak_bytes", c.build_peak_bytes},
                      {"late_points", c.late_points}};
  o["options"] = json_fields::Options(r.options);
  return o.dump();
}

}  // namespace boresight

#include "core/pipeline/calibration_io.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

const char* kConvention =
    "body_from_lidar: p_body = R_body_from_lidar * p_lidar + lever_arm_body. Body frame x "
    "forward, y right, z down; lidar frame x right, y forward, z up (Velodyne). "
    "R_body_from_lidar = Rz(yaw) * Ry(pitch) * Rx(roll), angles in degrees; lever arm in "
    "metres in the body frame.";

void EmitSix(YAML::Emitter& out, const std::array<double, 6>& v) {
  out << YAML::BeginMap;
  for (int i = 0; i < 6; ++i)
    out << YAML::Key << Extrinsics::ParameterName(i) << YAML::Value << v[i];
  out << YAML::EndMap;
}
void EmitSix(YAML::Emitter& out, const std::array<bool, 6>& v) {
  out << YAML::BeginMap;
  for (int i = 0; i < 6; ++i)
    out << YAML::Key << Extrinsics::ParameterName(i) << YAML::Value << v[i];
  out << YAML::EndMap;
}
std::array<double, 6> Six(const Extrinsics& e) {
  std::array<double, 6> v;
  for (int i = 0; i < 6; ++i) v[i] = e[i];
  return v;
}
void EmitStats(YAML::Emitter& out, const ResidualStatistics& s) {
  out << YAML::BeginMap << YAML::Key << "count" << YAML::Value << s.count << YAML::Key << "rms"
      << YAML::Value << s.rms_m << YAML::Key << "q0" << YAML::Value << s.q0_m << YAML::Key << "q1"
      << YAML::Value << s.q1_m << YAML::Key << "median" << YAML::Value << s.median_m << YAML::Key
      << "q3" << YAML::Value << s.q3_m << YAML::Key << "q4" << YAML::Value << s.q4_m
      << YAML::EndMap;
}
nlohmann::json StatsJson(const ResidualStatistics& s) {
  return {{"count", s.count},     {"rms", s.rms_m}, {"q0", s.q0_m}, {"q1", s.q1_m},
          {"median", s.median_m}, {"q3", s.q3_m},   {"q4", s.q4_m}};
}
// JSON has no infinity: undetermined sigmas become null.
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
nlohmann::json SixJson(const Extrinsics& e) {
  nlohmann::json j;
  for (int i = 0; i < 6; ++i) j[Extrinsics::ParameterName(i)] = e[i];
  return j;
}

// qa.split_test: computed, the worst ratio and its parameter, per parameter the halves'
// values, difference and ratio (.nan: not compared), the summary sentence.
void EmitSplitTest(YAML::Emitter& out, const SplitTest& t) {
  out << YAML::Key << "split_test" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "computed" << YAML::Value << t.computed;
  if (t.computed) {
    out << YAML::Key << "worst_ratio" << YAML::Value << t.worst_ratio;
    out << YAML::Key << "worst_parameter" << YAML::Value
        << (t.worst_parameter >= 0 ? SolverParameterName(t.worst_parameter) : "");
    out << YAML::Key << "agrees" << YAML::Value << t.Agrees();
    out << YAML::Key << "points" << YAML::Value << YAML::Flow << YAML::BeginSeq << t.points_first
        << t.points_second << YAML::EndSeq;
    out << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
    for (int i = 0; i < kSolverParameterCount; ++i) {
      out << YAML::Key << SolverParameterName(i) << YAML::Value << YAML::Flow << YAML::BeginMap
          << YAML::Key << "first" << YAML::Value << t.first_half(i) << YAML::Key << "second"
          << YAML::Value << t.second_half(i) << YAML::Key << "difference" << YAML::Value
          << t.difference(i) << YAML::Key << "ratio" << YAML::Value << t.ratio(i) << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::Key << "summary" << YAML::Value << t.Summary();
  out << YAML::EndMap;
}

nlohmann::json SplitTestJson(const SplitTest& t) {
  nlohmann::json j = {{"computed", t.computed}, {"summary", t.Summary()}};
  if (!t.computed) return j;
  j["worst_ratio"] = Number(t.worst_ratio);
  j["worst_parameter"] =
      t.worst_parameter >= 0 ? nlohmann::json(SolverParameterName(t.worst_parameter)) : nullptr;
  j["agrees"] = t.Agrees();
  j["points"] = {t.points_first, t.points_second};
  for (int i = 0; i < kSolverParameterCount; ++i) {
    j["parameters"][SolverParameterName(i)] = {{"first", Number(t.first_half(i))},
                                               {"second", Number(t.second_half(i))},
                                               {"difference", Number(t.difference(i))},
                                               {"ratio", Number(t.ratio(i))}};
  }
  return j;
}

void RequireUsable(const CalibrationResult& result) {
  if (!result.usable) throw Error("no calibration to write: " + result.message);
}

}  // namespace

TimeOffsetSummary TimeOffsetOf(const CalibrationResult& result) {
  TimeOffsetSummary t;
  t.lidar_time_offset_s = result.lidar_time_offset_s;
  t.initial_lidar_time_offset_s = result.initial_lidar_time_offset_s;
  t.fixed = !result.solve.time_offset_estimated;
  if (t.fixed) {
    t.sigma_s = 0.0;
    t.determined = true;
    t.correlation_with_x = 0.0;
    return t;
  }
  t.sigma_s = result.solve.Sigma()[kTimeOffsetIndex];
  t.determined = result.solve.observability.parameters[kTimeOffsetIndex].determined;
  t.correlation_with_x = result.solve.correlation(kTimeOffsetIndex, 3);
  return t;
}

std::string CalibrationToYaml(const CalibrationResult& result) {
  RequireUsable(result);
  const auto sigma7 = result.solve.Sigma();
  std::array<double, 6> sigma;
  std::array<bool, 6> determined, fixed;
  for (int i = 0; i < 6; ++i) {
    sigma[i] = sigma7[i];
    determined[i] = result.solve.observability.parameters[i].determined;
    fixed[i] = result.options.solver.fixed[i];
  }
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  out << YAML::Key << "boresight_calibration" << YAML::Value << kCalibrationSchemaVersion;
  out << YAML::Key << "software_version" << YAML::Value << result.software_version;
  out << YAML::Key << "flight" << YAML::Value << result.flight_name;
  out << YAML::Key << "convention" << YAML::Value << kConvention;
  out << YAML::Key << "body_from_lidar" << YAML::Value << YAML::BeginMap;
  for (int i = 0; i < 6; ++i)
    out << YAML::Key << Extrinsics::ParameterName(i) << YAML::Value << result.estimate[i];
  const Eigen::Vector4d q = result.estimate.QuaternionWxyz();
  out << YAML::Key << "quaternion_wxyz" << YAML::Value << YAML::Flow << YAML::BeginSeq << q(0)
      << q(1) << q(2) << q(3) << YAML::EndSeq;
  out << YAML::Key << "sigma" << YAML::Value;
  EmitSix(out, sigma);
  out << YAML::Key << "determined" << YAML::Value;
  EmitSix(out, determined);
  out << YAML::Key << "fixed" << YAML::Value;
  EmitSix(out, fixed);
  out << YAML::EndMap;
  const TimeOffsetSummary time = TimeOffsetOf(result);
  out << YAML::Key << "time" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "lidar_time_offset_s" << YAML::Value << time.lidar_time_offset_s;
  out << YAML::Key << "sigma_s" << YAML::Value << time.sigma_s;
  out << YAML::Key << "determined" << YAML::Value << time.determined;
  out << YAML::Key << "fixed" << YAML::Value << time.fixed;
  out << YAML::Key << "initial_lidar_time_offset_s" << YAML::Value
      << time.initial_lidar_time_offset_s;
  out << YAML::Key << "correlation_with_x_m" << YAML::Value << time.correlation_with_x;
  out << YAML::EndMap;
  if (result.information_floor.computed) {
    const InformationFloorEstimate& f = result.information_floor;
    out << YAML::Key << "information_floor" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "sigma" << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (int i = 0; i < kSolverParameterCount; ++i)
      out << YAML::Key << SolverParameterName(i) << YAML::Value << f.sigma(i);
    out << YAML::EndMap;
    out << YAML::Key << "points" << YAML::Value << f.points;
    out << YAML::Key << "records" << YAML::Value << f.records;
    out << YAML::Key << "range_sigma_m" << YAML::Value << f.noise.range_sigma_m;
    out << YAML::Key << "ins_sigma_horizontal_m" << YAML::Value << f.noise.ins_sigma_horizontal_m;
    out << YAML::Key << "ins_sigma_vertical_m" << YAML::Value << f.noise.ins_sigma_vertical_m;
    out << YAML::Key << "ins_sigma_roll_pitch_deg" << YAML::Value
        << f.noise.ins_sigma_roll_pitch_deg;
    out << YAML::Key << "ins_sigma_heading_deg" << YAML::Value << f.noise.ins_sigma_heading_deg;
    if (f.noise.Slow()) {
      out << YAML::Key << "slow_position_sigma_m" << YAML::Value << f.noise.slow_position_sigma_m;
      out << YAML::Key << "slow_roll_pitch_sigma_deg" << YAML::Value
          << f.noise.slow_roll_pitch_sigma_deg;
      out << YAML::Key << "slow_heading_sigma_deg" << YAML::Value << f.noise.slow_heading_sigma_deg;
      out << YAML::Key << "slow_correlation_time_s" << YAML::Value
          << f.noise.slow_correlation_time_s;
    }
    out << YAML::EndMap;
  }
  out << YAML::Key << "correlation" << YAML::Value << YAML::BeginSeq;
  for (int r = 0; r < 6; ++r) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int c = 0; c < 6; ++c) out << result.solve.correlation(r, c);
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "observability" << YAML::Value << YAML::BeginMap << YAML::Key
      << "condition_number" << YAML::Value << result.solve.observability.condition_number
      << YAML::Key << "advice" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : result.solve.observability.parameters) {
    if (!p.advice.empty()) out << p.advice;
  }
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "initial_body_from_lidar" << YAML::Value;
  EmitSix(out, Six(result.initial));
  out << YAML::Key << "qa" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rounds" << YAML::Value << result.history.size();
  out << YAML::Key << "points" << YAML::Value << result.solve.point_count;
  out << YAML::Key << "outliers_left_out" << YAML::Value << result.solve.outliers_rejected;
  out << YAML::Key << "outlier_limit_m" << YAML::Value << result.solve.outlier_limit_m;
  out << YAML::Key << "planes" << YAML::Value << result.solve.group_count;
  out << YAML::Key << "lines" << YAML::Value << result.lines.size();
  out << YAML::Key << "sigma0_m" << YAML::Value << result.solve.sigma0_m;
  out << YAML::Key << "residuals_before_m" << YAML::Value;
  EmitStats(out, result.solve.residuals_before);
  out << YAML::Key << "residuals_after_m" << YAML::Value;
  EmitStats(out, result.solve.residuals_after);
  out << YAML::Key << "trajectory_correction" << YAML::Value << YAML::BeginSeq;
  for (const TrajectoryCorrection::Line& l : result.solve.trajectory.lines) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "line" << YAML::Value << l.line_id
        << YAML::Key << "mean_m" << YAML::Value << YAML::Flow << YAML::BeginSeq << l.mean_m.x()
        << l.mean_m.y() << l.mean_m.z() << YAML::EndSeq << YAML::Key << "max_m" << YAML::Value
        << l.max_m << YAML::Key << "sigma_m" << YAML::Value << l.sigma_m << YAML::EndMap;
  }
  out << YAML::EndSeq;
  EmitSplitTest(out, result.split_test);
  out << YAML::EndMap;
  out << YAML::Key << "history" << YAML::Value << YAML::BeginSeq;
  for (const OuterIteration& h : result.history) {
    out << YAML::BeginMap << YAML::Key << "round" << YAML::Value << h.index << YAML::Key << "cost"
        << YAML::Value << h.cost << YAML::Key << "solver_iterations" << YAML::Value
        << h.solver_iterations << YAML::Key << "planes_detected" << YAML::Value << h.planes_detected
        << YAML::Key << "planes_refitted" << YAML::Value << h.planes_refitted << YAML::Key
        << "groups" << YAML::Value << h.groups << YAML::Key << "points" << YAML::Value
        << h.points_used << YAML::Key << "residual_rms_m" << YAML::Value << h.residuals.rms_m
        << YAML::Key << "residual_median_m" << YAML::Value << h.residuals.median_m;
    for (int i = 0; i < 6; ++i)
      out << YAML::Key << Extrinsics::ParameterName(i) << YAML::Value << h.estimate[i];
    out << YAML::Key << "lidar_time_offset_s" << YAML::Value << h.lidar_time_offset_s;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Comment(kLinePairSeparationDefinition);
  out << YAML::Key << "line_pairs" << YAML::Value << YAML::BeginSeq;
  for (const LinePairSeparation& p : result.line_pairs) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "line_a" << YAML::Value << p.line_a
        << YAML::Key << "line_b" << YAML::Value << p.line_b << YAML::Key << "shared_groups"
        << YAML::Value << p.shared_groups << YAML::Key << "separation_before_m" << YAML::Value
        << p.mean_before_m << YAML::Key << "separation_after_m" << YAML::Value << p.mean_after_m
        << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "lines" << YAML::Value << YAML::BeginSeq;
  for (const FlightLine& l : result.lines) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << l.id << YAML::Key
        << "begin_time_gps_sow" << YAML::Value << l.begin_time_gps_sow << YAML::Key
        << "end_time_gps_sow" << YAML::Value << l.end_time_gps_sow << YAML::Key << "heading_deg"
        << YAML::Value << l.heading_deg << YAML::Key << "height_m" << YAML::Value << l.height_m
        << YAML::Key << "point_count" << YAML::Value << l.point_count << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "inputs" << YAML::Value << YAML::BeginSeq;
  for (const InputFile& f : result.inputs) {
    out << YAML::BeginMap << YAML::Key << "role" << YAML::Value << f.role << YAML::Key << "path"
        << YAML::Value << f.path << YAML::Key << "size_bytes" << YAML::Value << f.size_bytes
        << YAML::Key << "sha256" << YAML::Value << f.sha256 << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "options" << YAML::Value << YAML::Load(PipelineOptionsToYaml(result.options));
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void WriteCalibrationYaml(const CalibrationResult& result, const std::string& path) {
  WriteFileAtomically(path, CalibrationToYaml(result));
}

std::string CalibrationReportJson(const CalibrationResult& result) {
  RequireUsable(result);
  using nlohmann::json;
  json j;
  j["boresight_report"] = kCalibrationSchemaVersion;
  j["software_version"] = result.software_version;
  j["flight"] = result.flight_name;
  j["convention"] = kConvention;
  j["body_from_lidar"] = SixJson(result.estimate);
  const Eigen::Vector4d q = result.estimate.QuaternionWxyz();
  j["body_from_lidar"]["quaternion_wxyz"] = {q(0), q(1), q(2), q(3)};
  const auto sigma = result.solve.Sigma();
  for (int i = 0; i < 6; ++i) {
    const auto& v = result.solve.observability.parameters[i];
    j["body_from_lidar"]["sigma"][Extrinsics::ParameterName(i)] = Number(sigma[i]);
    j["body_from_lidar"]["determined"][Extrinsics::ParameterName(i)] = v.determined;
    j["body_from_lidar"]["fixed"][Extrinsics::ParameterName(i)] = result.options.solver.fixed[i];
    j["observability"]["parameters"][Extrinsics::ParameterName(i)] = {
        {"variance_inflation", Number(v.variance_inflation)},
        {"most_correlated_with",
         v.most_correlated_with >= 0 ? json(SolverParameterName(v.most_correlated_with)) : json()},
        {"correlation", Number(v.correlation)},
        {"advice", v.advice},
        {"trajectory_inflation", Number(v.trajectory_inflation)},
        {"trajectory_note", v.trajectory_note}};
    j["observability"]["normal_eigenvalues"].push_back(
        result.solve.observability.normal_eigenvalues(i));
  }
  j["observability"]["condition_number"] = Number(result.solve.observability.condition_number);
  {
    const TimeOffsetSummary time = TimeOffsetOf(result);
    const auto& v = result.solve.observability.parameters[kTimeOffsetIndex];
    j["time"] = {{"lidar_time_offset_s", time.lidar_time_offset_s},
                 {"sigma_s", Number(time.sigma_s)},
                 {"determined", time.determined},
                 {"fixed", time.fixed},
                 {"initial_lidar_time_offset_s", time.initial_lidar_time_offset_s},
                 {"correlation_with_x_m", Number(time.correlation_with_x)},
                 {"advice", v.advice},
                 {"trajectory_inflation", Number(v.trajectory_inflation)},
                 {"trajectory_note", v.trajectory_note}};
    if (!result.lidar_clock_check.empty())
      j["time"]["lidar_clock_check"] = result.lidar_clock_check;
  }
  if (result.information_floor.computed) {
    const InformationFloorEstimate& f = result.information_floor;
    json sigma_floor;
    for (int i = 0; i < kSolverParameterCount; ++i)
      sigma_floor[SolverParameterName(i)] = Number(f.sigma(i));
    j["information_floor"] = {{"sigma", sigma_floor},
                              {"points", f.points},
                              {"records", f.records},
                              {"range_sigma_m", f.noise.range_sigma_m},
                              {"ins_sigma_horizontal_m", f.noise.ins_sigma_horizontal_m},
                              {"ins_sigma_vertical_m", f.noise.ins_sigma_vertical_m},
                              {"ins_sigma_roll_pitch_deg", f.noise.ins_sigma_roll_pitch_deg},
                              {"ins_sigma_heading_deg", f.noise.ins_sigma_heading_deg},
                              {"slow_position_sigma_m", f.noise.slow_position_sigma_m},
                              {"slow_roll_pitch_sigma_deg", f.noise.slow_roll_pitch_sigma_deg},
                              {"slow_heading_sigma_deg", f.noise.slow_heading_sigma_deg},
                              {"slow_correlation_time_s", f.noise.slow_correlation_time_s}};
  }
  for (int r = 0; r < 6; ++r) {
    json row = json::array();
    for (int c = 0; c < 6; ++c) row.push_back(Number(result.solve.correlation(r, c)));
    j["correlation"].push_back(row);
  }
  j["initial_body_from_lidar"] = SixJson(result.initial);
  j["qa"] = {{"rounds", result.history.size()},
             {"points", result.solve.point_count},
             {"outliers_left_out", result.solve.outliers_rejected},
             {"outlier_limit_m", Number(result.solve.outlier_limit_m)},
             {"planes", result.solve.group_count},
             {"lines", result.lines.size()},
             {"sigma0_m", Number(result.solve.sigma0_m)},
             {"residuals_before_m", StatsJson(result.solve.residuals_before)},
             {"residuals_after_m", StatsJson(result.solve.residuals_after)},
             {"split_test", SplitTestJson(result.split_test)}};
  {
    const TrajectoryCorrection& t = result.solve.trajectory;
    json tc = {{"knot_times_s", t.knot_times_s}, {"knot_sigma_m", t.knot_sigma_m}};
    tc["knot_offsets_m"] = json::array();
    for (const Eigen::Vector3d& c : t.knot_offsets_m)
      tc["knot_offsets_m"].push_back({c.x(), c.y(), c.z()});
    if (!t.knot_attitude_deg.empty()) {
      tc["knot_attitude_deg"] = json::array();
      for (const Eigen::Vector3d& a : t.knot_attitude_deg)
        tc["knot_attitude_deg"].push_back({a.x(), a.y(), a.z()});
    }
    tc["lines"] = json::array();
    for (const TrajectoryCorrection::Line& l : t.lines) {
      json line = {{"line", l.line_id},
                   {"mean_m", {l.mean_m.x(), l.mean_m.y(), l.mean_m.z()}},
                   {"max_m", l.max_m},
                   {"sigma_m", Number(l.sigma_m)}};
      if (!t.knot_attitude_deg.empty()) {
        const Eigen::Vector3d& a = l.mean_attitude_deg;
        line["mean_attitude_deg"] = {a.x(), a.y(), a.z()};
      }
      tc["lines"].push_back(line);
    }
    j["trajectory_correction"] = tc;
  }
  for (const OuterIteration& h : result.history) {
    json e = SixJson(h.estimate);
    e["round"] = h.index;
    e["cost"] = h.cost;
    e["solver_iterations"] = h.solver_iterations;
    e["planes_detected"] = h.planes_detected;
    e["planes_refitted"] = h.planes_refitted;
    e["groups"] = h.groups;
    e["points"] = h.points_used;
    e["residuals_m"] = StatsJson(h.residuals);
    e["max_angle_change_deg"] = h.max_angle_change_deg;
    e["max_lever_change_m"] = h.max_lever_change_m;
    e["lidar_time_offset_s"] = h.lidar_time_offset_s;
    j["history"].push_back(e);
  }
  for (const SolverIteration& it : result.solve.iterations) {
    json e = SixJson(it.estimate);
    e["iteration"] = it.iteration;
    e["cost"] = it.cost;
    e["cost_change"] = it.cost_change;
    e["gradient_norm"] = it.gradient_norm;
    e["step_norm"] = it.step_norm;
    e["step_successful"] = it.step_successful;
    j["last_round_iterations"].push_back(e);
  }
  j["line_pairs_definition"] = kLinePairSeparationDefinition;
  for (const LinePairSeparation& p : result.line_pairs) {
    j["line_pairs"].push_back({{"line_a", p.line_a},
                               {"line_b", p.line_b},
                               {"shared_groups", p.shared_groups},
                               {"separation_before_m", p.mean_before_m},
                               {"separation_after_m", p.mean_after_m}});
  }
  for (const FlightLine& l : result.lines) {
    j["lines"].push_back({{"id", l.id},
                          {"begin_time_gps_sow", l.begin_time_gps_sow},
                          {"end_time_gps_sow", l.end_time_gps_sow},
                          {"heading_deg", l.heading_deg},
                          {"height_m", l.height_m},
                          {"point_count", l.point_count}});
  }
  for (const InputFile& f : result.inputs) {
    j["inputs"].push_back(
        {{"role", f.role}, {"path", f.path}, {"size_bytes", f.size_bytes}, {"sha256", f.sha256}});
  }
  for (const StageTiming& t : result.timings) j["timings_s"][t.stage] = t.seconds;
  for (const StageTiming& t : result.timings) j["peak_rss_bytes"][t.stage] = t.peak_rss_bytes;
  for (const std::string& key : PipelineOptionKeys())
    j["options"][key] = GetPipelineOption(result.options, key);
  return j.dump(2) + "\n";
}

void WriteCalibrationReportJson(const CalibrationResult& result, const std::string& path) {
  WriteFileAtomically(path, CalibrationReportJson(result));
}

namespace {

// The keys of a calibration file, read with ParseCalibrationYaml's checked accessors.
template <typename Need, typename Number, typename Flag>
CalibrationFile CalibrationFileFromYaml(const YAML::Node& root, const std::string& source,
                                        const Need& need, const Number& number, const Flag& flag) {
  CalibrationFile file;
  const double version = number(root, "boresight_calibration");
  if (version != kCalibrationSchemaVersion) {
    std::ostringstream text;
    text << version;
    throw Error(FileErrorMessage(
        source, "boresight_calibration: unsupported schema version " + text.str()));
  }
  file.schema_version = kCalibrationSchemaVersion;
  if (root["software_version"]) file.software_version = root["software_version"].as<std::string>();
  if (root["flight"]) file.flight_name = root["flight"].as<std::string>();
  const YAML::Node b = need(root, "body_from_lidar");
  const YAML::Node sigma = need(b, "sigma");
  const YAML::Node determined = need(b, "determined");
  for (int i = 0; i < 6; ++i) {
    const std::string k = Extrinsics::ParameterName(i);
    file.body_from_lidar[i] = number(b, k);
    file.sigma[i] = number(sigma, k);
    file.determined[i] = flag(determined, k);
    if (b["fixed"]) file.fixed[i] = flag(b["fixed"], k);
  }
  if (root["time"]) {  // absent in files written before the time offset was estimated
    const YAML::Node t = root["time"];
    file.time.lidar_time_offset_s = number(t, "lidar_time_offset_s");
    file.time.sigma_s = number(t, "sigma_s");
    file.time.determined = flag(t, "determined");
    file.time.fixed = flag(t, "fixed");
    if (t["initial_lidar_time_offset_s"])
      file.time.initial_lidar_time_offset_s = number(t, "initial_lidar_time_offset_s");
    if (t["correlation_with_x_m"]) file.time.correlation_with_x = number(t, "correlation_with_x_m");
  }
  const YAML::Node corr = need(root, "correlation");
  if (!corr.IsSequence() || corr.size() != 6)
    throw Error(FileErrorMessage(source, "correlation must be 6 rows"));
  for (int r = 0; r < 6; ++r) {
    if (!corr[r].IsSequence() || corr[r].size() != 6)
      throw Error(FileErrorMessage(source, "correlation must be 6 x 6"));
    for (int c = 0; c < 6; ++c) {
      try {
        file.correlation(r, c) = corr[r][c].as<double>();
      } catch (const YAML::Exception&) {
        throw Error(FileErrorMessage(source, "correlation: row " + std::to_string(r + 1) +
                                                 ", column " + std::to_string(c + 1) +
                                                 " is not a number"));
      }
    }
  }
  if (root["initial_body_from_lidar"]) {
    for (int i = 0; i < 6; ++i)
      file.initial_body_from_lidar[i] =
          number(root["initial_body_from_lidar"], Extrinsics::ParameterName(i));
  }
  if (root["inputs"] && root["inputs"].IsSequence()) {
    for (const auto& n : root["inputs"]) {
      InputFile f;
      f.role = n["role"].as<std::string>("");
      f.path = n["path"].as<std::string>("");
      f.size_bytes = n["size_bytes"].as<std::uint64_t>(0);
      f.sha256 = n["sha256"].as<std::string>("");
      file.inputs.push_back(f);
    }
  }
  if (root["options"]) {
    YAML::Emitter e;
    e << root["options"];
    file.options = PipelineOptionsFromYaml(e.c_str(), source + ": options");
  }
  return file;
}

}  // namespace

CalibrationFile ParseCalibrationYaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(FileErrorMessage(source, std::string("not valid YAML: ") + e.what()));
  }
  auto need = [&](const YAML::Node& node, const std::string& key) {
    if (!node.IsMap() || !node[key])
      throw Error(FileErrorMessage(source, "missing key '" + key + "'"));
    return node[key];
  };
  auto number = [&](const YAML::Node& node, const std::string& key) {
    const YAML::Node v = need(node, key);
    try {
      return v.as<double>();
    } catch (const YAML::Exception&) {
      throw Error(FileErrorMessage(source, "key '" + key + "' is not a number"));
    }
  };
  auto flag = [&](const YAML::Node& node, const std::string& key) {
    try {
      return need(node, key).as<bool>();
    } catch (const YAML::Exception&) {
      throw Error(FileErrorMessage(source, "key '" + key + "' is not true/false"));
    }
  };
  if (!root.IsMap()) throw Error(FileErrorMessage(source, "not a calibration file (no mapping)"));
  try {
    return CalibrationFileFromYaml(root, source, need, number, flag);
  } catch (const YAML::Exception& e) {
    // A value of the wrong kind where the checks above do not look (e.g. a map for text).
    throw Error(FileErrorMessage(
        source, "line " + std::to_string(e.mark.line + 1) + ": unexpected value: " + e.msg));
  }
}

CalibrationFile ReadCalibrationYaml(const std::string& path) {
  return ParseCalibrationYaml(ReadWholeFile(path), path);
}

}  // namespace boresight

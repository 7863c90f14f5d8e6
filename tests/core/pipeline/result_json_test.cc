#include "core/pipeline/result_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/util/error.h"

namespace boresight {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Every field of a result set to a value of its own (1/3-style doubles that need all 17
// digits, non-finite values where a run can hold them).
CalibrationResult FullResult() {
  CalibrationResult r;
  r.usable = true;
  r.message = "converged \"quoted\"\nsecond line";
  r.flight_name = "unit flight";
  r.software_version = "9.8.7";
  for (int i = 0; i < 6; ++i) {
    r.initial[i] = 0.1 * i + 1.0 / 3.0;
    r.estimate[i] = 0.2 * i + 2.0 / 7.0;
  }
  r.initial_lidar_time_offset_s = 0.004;
  r.lidar_time_offset_s = 0.0051234567890123;
  SolverResult& s = r.solve;
  s.converged = true;
  s.usable = true;
  s.message = "Ceres: CONVERGENCE";
  s.initial = r.initial;
  s.estimate = r.estimate;
  s.initial_time_offset_s = 1e-4;
  s.time_offset_s = 1.1234567e-3;
  s.time_offset_estimated = true;
  s.planes = {Eigen::Vector4d(0.1, 0.2, 0.97, -12.5), Eigen::Vector4d(1, 0, 0, 3.0 / 7.0)};
  s.trajectory.knot_times_s = {0.0, 10.0, 20.0};
  s.trajectory.knot_offsets_m = {Eigen::Vector3d(0.01, -0.02, 0.03),
                                 Eigen::Vector3d(0.001, 0.002, -0.003), Eigen::Vector3d::Zero()};
  s.trajectory.knot_sigma_m = {0.01, 0.02, 0.03};
  s.trajectory.lines.push_back({2, Eigen::Vector3d(0.1, 0.2, 0.3), 0.4, 0.05});
  SolverIteration it;
  it.iteration = 3;
  it.cost = 7.25;
  it.cost_change = 1e-9;
  it.gradient_norm = 0.5;
  it.step_norm = 0.25;
  it.step_successful = true;
  it.estimate = r.estimate;
  it.time_offset_s = 2e-3;
  s.iterations = {it, it};
  s.initial_cost = 100.5;
  s.final_cost = 7.25;
  s.sigma0_m = 0.021;
  s.point_count = 30532;
  s.group_count = 35;
  s.outliers_rejected = 90;
  s.outlier_limit_m = 0.082;
  s.residuals_before = {30622, 0.027, 1e-7, 0.008, 0.018, 0.03, 0.23};
  s.residuals_after = {30532, 0.021, 4e-7, 0.006, 0.013, 0.024, 0.085};
  for (int i = 0; i < kSolverParameterCount; ++i) {
    for (int j = 0; j < kSolverParameterCount; ++j) {
      s.covariance(i, j) = 1e-6 * (i + 1) * (j + 2) / 3.0;
      s.correlation(i, j) = i == j ? 1.0 : 0.01 * (i - j);
      s.observability.normal_eigenvectors(i, j) = 0.1 * i - 0.05 * j;
    }
    s.observability.normal_eigenvalues(i) = 0.5 + i;
    ParameterVerdict& v = s.observability.parameters[i];
    v.determined = i != 5;
    v.sigma = i == 5 ? kInf : 0.001 * (i + 1);
    v.variance_inflation = 1.5 + i;
    v.most_correlated_with = (i + 3) % kSolverParameterCount;
    v.correlation = -0.84;
    v.advice = i == 5 ? "fly a second height" : "";
    v.trajectory_inflation = 1.25 + i;
    v.trajectory_note = i == 2 ? "yaw: its formal 1 sigma is 3.2 times" : "";
  }
  s.covariance(5, 5) = kInf;
  s.observability.condition_number = 46.03;
  r.information_floor.computed = true;
  for (int i = 0; i < kSolverParameterCount; ++i) r.information_floor.sigma(i) = 1e-4 * (i + 1);
  r.information_floor.sigma(6) = kNaN;
  r.information_floor.points = 2234749;
  r.information_floor.records = 4680;
  r.information_floor.noise.range_sigma_m = 0.016;
  r.information_floor.noise.ins_sigma_heading_deg = 0.02;
  OuterIteration h;
  h.index = 0;
  h.estimate = r.initial;
  h.lidar_time_offset_s = 0.004;
  h.cost = 119.07950474343815;
  h.solver_iterations = 96;
  h.planes_detected = 483;
  h.groups = 36;
  h.points_used = 48608;
  h.turn_points_used = 1200;
  h.residuals = s.residuals_before;
  h.max_angle_change_deg = 1.41;
  h.max_lever_change_m = 0.0;
  h.time_offset_change_s = 1e-3;
  r.history.push_back(h);
  h.index = 1;
  h.scanned_lidar_time_offset_s = 0.0049;
  r.history.push_back(h);
  FlightLine line;
  line.id = 3;
  line.begin_time_gps_sow = 123617.5;
  line.end_time_gps_sow = 123626.05;
  line.heading_deg = -99.99998972188777;
  line.height_m = 185.00095238511312;
  line.mean_speed_mps = 6.1;
  line.length_m = 52.3;
  line.record_count = 1711;
  line.point_count = 896229;
  r.lines = {line};
  r.line_pairs = {{0, 3, 20, 1.4080792065341732, 0.00540396855139631}};
  r.inputs = {{"lidar", "/data/a b/lidar.pcap", 59941272, "7daa5ab2"}};
  r.timings = {{"read trajectory", 0.0358, 219955200}, {"detect planes", 47.6, 873181184}};
  r.line_clouds = {5900000, 2000000, 48000000, 96000000, 7};
  r.split_test.computed = true;
  r.split_test.message = "";
  r.split_test.points_first = 15000;
  r.split_test.points_second = 15532;
  for (int i = 0; i < kSolverParameterCount; ++i) {
    r.split_test.first_half(i) = 0.1 * i + 1.0 / 9.0;
    r.split_test.second_half(i) = 0.1 * i + 1.0 / 11.0;
    r.split_test.sigma_first(i) = 1e-3 * (i + 1);
    r.split_test.sigma_second(i) = 1.1e-3 * (i + 1);
    r.split_test.difference(i) = r.split_test.first_half(i) - r.split_test.second_half(i);
    r.split_test.ratio(i) = i == 6 ? kNaN : 1.0 + i / 7.0;
  }
  r.split_test.worst_parameter = 5;
  r.split_test.worst_ratio = 1.0 + 5 / 7.0;
  r.options.planes.distance_threshold_m = 0.0625;
  r.options.solver.fixed[5] = true;
  r.options.max_outer_iterations = 3;
  return r;
}

TEST(ResultJson, RoundTripIsLossless) {
  const CalibrationResult original = FullResult();
  const std::string text = CalibrationResultToJson(original);
  const CalibrationResult back = CalibrationResultFromJson(text, "result.json");
  // Written again, the text is the same: every field came back, bit for bit.
  EXPECT_EQ(CalibrationResultToJson(back), text);
  // Spot checks that the fields are where they belong (not only symmetric).
  EXPECT_EQ(back.message, original.message);
  EXPECT_EQ(back.estimate[4], original.estimate[4]);
  EXPECT_EQ(back.lidar_time_offset_s, original.lidar_time_offset_s);
  EXPECT_TRUE(std::isinf(back.solve.covariance(5, 5)));
  EXPECT_EQ(back.solve.covariance(6, 6), original.solve.covariance(6, 6));
  EXPECT_EQ(back.solve.trajectory.knot_offsets_m[0], original.solve.trajectory.knot_offsets_m[0]);
  EXPECT_EQ(back.solve.trajectory.lines.at(0).line_id, 2);
  EXPECT_EQ(back.solve.observability.parameters[5].advice, "fly a second height");
  EXPECT_EQ(back.solve.observability.parameters[2].trajectory_inflation, 3.25);
  EXPECT_EQ(back.solve.observability.parameters[2].trajectory_note,
            "yaw: its formal 1 sigma is 3.2 times");
  EXPECT_TRUE(std::isnan(back.information_floor.sigma(6)));
  EXPECT_EQ(back.information_floor.noise.ins_sigma_heading_deg, 0.02);
  EXPECT_TRUE(std::isnan(back.history[0].scanned_lidar_time_offset_s));
  EXPECT_EQ(back.history[1].scanned_lidar_time_offset_s, 0.0049);
  EXPECT_EQ(back.history[1].turn_points_used, 1200u);
  EXPECT_EQ(back.line_pairs.at(0).mean_after_m, 0.00540396855139631);
  EXPECT_EQ(back.inputs.at(0).size_bytes, 59941272u);
  EXPECT_EQ(back.timings.at(1).peak_rss_bytes, 873181184u);
  EXPECT_EQ(back.line_clouds.late_points, 7u);
  EXPECT_TRUE(back.split_test.computed);
  EXPECT_EQ(back.split_test.worst_parameter, 5);
  EXPECT_EQ(back.split_test.second_half(3), original.split_test.second_half(3));
  EXPECT_TRUE(std::isnan(back.split_test.ratio(6)));
  EXPECT_EQ(back.options.planes.distance_threshold_m, 0.0625);
  EXPECT_TRUE(back.options.solver.fixed[5]);
  EXPECT_EQ(back.options.max_outer_iterations, 3);
}

TEST(ResultJson, UnusableResultRoundTripsToo) {
  CalibrationResult r;  // a failed run: defaults, no floor, no history
  r.message = "the flight has 1 usable flight lines";
  const std::string text = CalibrationResultToJson(r);
  const CalibrationResult back = CalibrationResultFromJson(text, "r.json");
  EXPECT_FALSE(back.usable);
  EXPECT_FALSE(back.information_floor.computed);
  EXPECT_EQ(back.message, r.message);
  EXPECT_EQ(CalibrationResultToJson(back), text);
}

// The result block of a version 2 session file: the session's former key names.
TEST(ResultJson, ReadsTheResultOfVersion2Sessions) {
  const std::string six = R"({"roll_deg": 90, "pitch_deg": 0, "yaw_deg": 90, "x_m": 0.05,
      "y_m": 0.02, "z_m": 0.12})";
  const std::string stats =
      R"({"count": 10, "rms_m": 0.02, "q0_m": 0, "q1_m": 0.01, "median_m": 0.015, "q3_m": 0.02,
          "q4_m": 0.05})";
  std::string rows = "[";
  for (int r = 0; r < 6; ++r) rows += std::string(r ? "," : "") + "[1,0,0,0,0,0]";
  rows += "]";
  std::string parameters = "[";
  for (int i = 0; i < 6; ++i) {
    parameters += std::string(i ? "," : "") +
                  R"({"determined": true, "sigma": 0.001, "variance_inflation": 1.2,
                      "most_correlated_with": 3, "correlation": 0.5, "advice": ""})";
  }
  parameters += "]";
  const std::string text = R"({"usable": true, "message": "ok", "flight_name": "demo",
    "software_version": "0.1.0", "initial": )" +
                           six + R"(, "estimate": )" + six + R"(,
    "solve": {"converged": true, "cancelled": false, "usable": true, "message": "m",
      "initial": )" + six + R"(, "estimate": )" +
                           six + R"(, "planes": [[0, 0, 1, -5]],
      "iterations": [], "initial_cost": 2, "final_cost": 1, "sigma0_m": 0.02,
      "point_count": 10, "group_count": 1, "residuals_before": )" +
                           stats + R"(, "residuals_after": )" + stats + R"(, "covariance": )" +
                           rows + R"(, "correlation": )" + rows + R"(,
      "observability": {"parameters": )" +
                           parameters + R"(, "normal_eigenvalues": [[1],[1],[1],[1],[1],[1]],
        "normal_eigenvectors": )" +
                           rows + R"(, "condition_number": 3}},
    "information_floor": {"sigma": [1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3, "nan"], "points": 5,
      "records": 2, "range_sigma_m": 0.015},
    "history": [{"index": 0, "estimate": )" +
                           six + R"(, "cost": 1, "solver_iterations": 4,
      "planes_detected": 9, "groups": 3, "points_used": 77, "residuals": )" +
                           stats + R"(,
      "max_angle_change_deg": 0.1, "max_lever_change_m": 0.01, "lidar_time_offset_s": 0.001,
      "time_offset_change_s": 0.0005, "turn_points_used": 12}],
    "lines": [], "line_pairs": [{"line_a": 0, "line_b": 1, "shared_groups": 2,
      "mean_before_m": 0.5, "mean_after_m": 0.01}],
    "inputs": [{"role": "lidar", "path": "/x/lidar.pcap", "size_bytes": "59941272",
      "sha256": "ab"}],
    "timings": [{"stage": "solve", "seconds": 1.5}], "options": {"max_outer_iterations": "4"}})";
  const CalibrationResult r = CalibrationResultFromJson(text, "old.bsession.json");
  EXPECT_EQ(r.flight_name, "demo");
  EXPECT_EQ(r.estimate.yaw_deg, 90);
  ASSERT_EQ(r.history.size(), 1u);
  EXPECT_EQ(r.history[0].points_used, 77u);
  EXPECT_EQ(r.history[0].turn_points_used, 12u);
  EXPECT_EQ(r.history[0].residuals.count, 10u);
  EXPECT_EQ(r.line_pairs.at(0).mean_before_m, 0.5);
  EXPECT_EQ(r.inputs.at(0).size_bytes, 59941272u);
  EXPECT_EQ(r.timings.at(0).peak_rss_bytes, 0u);
  EXPECT_EQ(r.information_floor.sigma(3), 1e-3);
  EXPECT_EQ(r.solve.observability.parameters[2].trajectory_inflation, 1.0);  // not in the file
  EXPECT_TRUE(r.solve.observability.parameters[2].trajectory_note.empty());
  EXPECT_TRUE(std::isnan(r.information_floor.sigma(6)));
  EXPECT_EQ(r.options.max_outer_iterations, 4);
  // Six-parameter matrices of files older than the time offset fill the leading block.
  EXPECT_EQ(r.solve.covariance(0, 0), 1.0);
}

std::string ErrorOf(const std::string& text) {
  try {
    CalibrationResultFromJson(text, "bad.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ResultJson, BadInputNamesTheFileAndTheKey) {
  const std::string good = CalibrationResultToJson(FullResult());
  EXPECT_NE(ErrorOf("{not json").find("bad.json"), std::string::npos);
  EXPECT_NE(ErrorOf("[1, 2]").find("not a JSON object"), std::string::npos);
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  const std::string cost = ErrorOf(replaced("\"cost\":119.07950474343815", "\"cost\":\"abc\""));
  EXPECT_NE(cost.find("history[0].cost"), std::string::npos) << cost;
  EXPECT_NE(cost.find("bad.json"), std::string::npos) << cost;
  const std::string count = ErrorOf(replaced("\"points\":48608", "\"points\":-3"));
  EXPECT_NE(count.find("history[0].points"), std::string::npos) << count;
  const std::string huge = ErrorOf(replaced("\"points\":48608", "\"points\":1e300"));
  EXPECT_NE(huge.find("is not a count"), std::string::npos) << huge;
  const std::string newer = ErrorOf(replaced("\"boresight_result\":1", "\"boresight_result\":9"));
  EXPECT_NE(newer.find("newer version"), std::string::npos) << newer;
  const std::string option =
      ErrorOf(replaced("\"max_outer_iterations\":\"3\"", "\"max_outer_iteratons\":\"3\""));
  EXPECT_NE(option.find("options"), std::string::npos) << option;
  EXPECT_NE(ErrorOf("{}").find("is missing"), std::string::npos);
}

}  // namespace
}  // namespace boresight

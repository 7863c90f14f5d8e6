#pragma once
// The exported calibration files.
//
// calibration.yaml (schema `boresight_calibration: 1`; keys are stable, new keys may be added):
//   boresight_calibration: 1
//   software_version: "0.1.0"
//   flight: "demo"
//   convention: "body_from_lidar: p_body = R_body_from_lidar * p_lidar + lever_arm_body; ..."
//   body_from_lidar:
//     roll_deg, pitch_deg, yaw_deg: Z-Y-X angles, deg  (R = Rz(yaw) Ry(pitch) Rx(roll))
//     x_m, y_m, z_m:                lever arm in the body frame (x fwd, y right, z down), m
//     quaternion_wxyz: [w, x, y, z] of R_body_from_lidar, w >= 0
//     sigma:      {same six keys}: 1 sigma (deg, m); .inf when not determined, 0 when fixed
//     determined: {same six keys}: true/false
//     fixed:      {same six keys}: true/false (held at the initial value)
//   time:         the LiDAR time offset (LiDAR time + offset = trajectory time)
//     lidar_time_offset_s: s; sigma_s: 1 sigma, s (0 when fixed); determined, fixed: true/false
//     initial_lidar_time_offset_s: the manifest's, s; correlation_with_x_m: with lever arm x
//   correlation: 6 rows of 6 numbers, order roll, pitch, yaw, x, y, z
//   observability: {condition_number, advice: [sentences for undetermined parameters]}
//   initial_body_from_lidar: {six keys}
//   qa: {rounds, points, outliers_left_out, outlier_limit_m, planes, lines, sigma0_m,
//        residuals_before/after_m: {rms, q0..q4},
//        trajectory_correction: [{line, mean_m: [e, n, u], max_m, sigma_m}] (local frame),
//        split_test: {computed, worst_ratio, worst_parameter, agrees, points: [first, second],
//                     parameters: {seven keys: {first, second, difference, ratio}}, summary}}
//   history: [{round, cost, solver_iterations, planes_detected, planes_refitted, groups, points,
//              residual_rms_m, residual_median_m, roll_deg .. z_m, lidar_time_offset_s}]
//   line_pairs: [{line_a, line_b, shared_groups, separation_before_m, separation_after_m}]
//   lines: [{id, begin_time_gps_sow, end_time_gps_sow, heading_deg, height_m, point_count}]
//   inputs: [{role, path, size_bytes, sha256}]
//   options: the PipelineOptions used (PipelineOptionsToYaml)
//
// report.json carries the same (JSON keys as above, `time` with the advice, and
// trajectory_correction: {knot_times_s, knot_offsets_m, knot_sigma_m, lines}) plus the last
// round's solver iterations, stage timings and peak memory, for plots.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/pipeline/pipeline.h"

namespace boresight {

constexpr int kCalibrationSchemaVersion = 1;

// Throws Error when the result is not usable (nothing that looks like a valid calibration is
// ever produced for a failed run).
std::string CalibrationToYaml(const CalibrationResult& result);
void WriteCalibrationYaml(const CalibrationResult& result, const std::string& path);  // atomic
std::string CalibrationReportJson(const CalibrationResult& result);
void WriteCalibrationReportJson(const CalibrationResult& result, const std::string& path);

// What a calibration.yaml holds (the reader used by the desktop app and the tests).
// The LiDAR time offset as the calibration file states it (key `time:`): LiDAR time +
// lidar_time_offset_s = trajectory time. `fixed`: held at the manifest's value (asked for, or
// the flight has no motion to estimate it from); sigma_s is then 0.
struct TimeOffsetSummary {
  double lidar_time_offset_s = 0.0;  // s
  double sigma_s = 0.0;              // 1 sigma, s (infinity: no information)
  bool determined = true;
  bool fixed = true;
  double initial_lidar_time_offset_s = 0.0;  // the manifest's, s
  double correlation_with_x = 0.0;           // with lever arm x, the parameter it trades with
};
TimeOffsetSummary TimeOffsetOf(const CalibrationResult& result);

struct CalibrationFile {
  int schema_version = kCalibrationSchemaVersion;
  std::string software_version;
  std::string flight_name;
  Extrinsics body_from_lidar;
  std::array<double, 6> sigma = {0, 0, 0, 0, 0, 0};
  std::array<bool, 6> determined = {true, true, true, true, true, true};
  std::array<bool, 6> fixed = {false, false, false, false, false, false};
  Eigen::Matrix<double, 6, 6> correlation = Eigen::Matrix<double, 6, 6>::Identity();
  Extrinsics initial_body_from_lidar;
  TimeOffsetSummary time;
  std::vector<InputFile> inputs;
  PipelineOptions options;
};
// Throws Error naming the file and the key that is missing or wrong.
CalibrationFile ReadCalibrationYaml(const std::string& path);
CalibrationFile ParseCalibrationYaml(const std::string& text, const std::string& source);

}  // namespace boresight

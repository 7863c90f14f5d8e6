#pragma once
// The lossless JSON form of a CalibrationResult: everything the run returned, so that a result
// read back exports, shows and reports exactly what the run did. The desktop app's session
// file embeds it; report.json (calibration_io.h) is the documented view of it for plots.
//
//   { "boresight_result": 1, "usable", "message", "flight", "software_version",
//     "initial_body_from_lidar": {six}, "body_from_lidar": {six},
//     "initial_lidar_time_offset_s", "lidar_time_offset_s",
//     "solve": { every SolverResult field: planes, trajectory_correction, iterations,
//                covariance and correlation (7 rows of 7: roll .. z, time offset),
//                observability {parameters [7], normal_eigenvalues, ...}, residuals },
//     "information_floor": { sigma {7 keys}, points, records, noise {5 sigmas} }  (optional),
//     "split_test": { computed, message, points_first/second, worst_parameter, worst_ratio,
//                     first_half, second_half, sigma_first, sigma_second, difference, ratio
//                     (7 numbers each) },
//     "history": [ {round, body_from_lidar, cost, points, turn_points, residuals_m, ...} ],
//     "lines": [ FlightLine ], "line_pairs": [ {line_a, line_b, shared_groups,
//     separation_before_m, separation_after_m} ], "inputs": [...],
//     "timings": [ {stage, seconds, peak_rss_bytes} ], "line_clouds": {LineCloudSummary},
//     "options": { every PipelineOptionKeys() key: its value as text } }
//
// Key names follow report.json where both hold a value. Numbers JSON cannot hold are the
// strings "inf", "-inf" and "nan"; doubles are written in their shortest exact form.
// The reader also takes the result block of version 2 session files (other key names for
// a few values, e.g. "index" for "round"), so that older sessions still open.

#include <string>

#include "core/pipeline/pipeline.h"

namespace boresight {

constexpr int kResultJsonVersion = 1;

// Compact JSON text (one line).
std::string CalibrationResultToJson(const CalibrationResult& result);

// Throws Error naming `source`, the key path (e.g. "history[2].cost", after `key_path` when
// the result is a part of a larger document, e.g. "last_result") and the problem.
CalibrationResult CalibrationResultFromJson(const std::string& text, const std::string& source,
                                            const std::string& key_path = "");

}  // namespace boresight

#pragma once
// The session file (.bsession.json): everything needed to come back to a calibration.
//
//   {
//     "format": "boresight-session", "version": 3,
//     "manifest": "/abs/path/flight.yaml",          flight manifest the session works on
//     "options": { "planes.distance_threshold_m": "0.07", ... },
//                                                  every PipelineOptionKeys() key, as text
//     "initial_extrinsics": { "roll_deg": 0, "pitch_deg": 0, "yaw_deg": 0,
//                             "x_m": 0, "y_m": 0, "z_m": 0 },
//     "manual_associations": {
//        "groups":   [ [ {"line": 0, "plane": 3}, {"line": 1, "plane": 2} ], ... ],
//        "excluded": [ {"line": 2, "plane": 0} ],
//        "splits":   [ [ {"line": 0, "plane": 1}, {"line": 1, "plane": 4} ] ] },
//     "last_result": { the whole CalibrationResult in the core's lossless JSON form
//                      (core/pipeline/result_json.h) }                         optional
//     "solver_trace": [ {"round": 0, "iteration": {SolverIteration}}, ... ]
//                                                  every solver iteration of the last run
//     "profile": { "a_east_m": 12.5, "a_north_m": -3, "b_east_m": 70, "b_north_m": 4,
//                  "width_m": 2 }            the profile's section, local ENU m; optional
//   }
//
// Numbers that JSON cannot hold are strings: "inf", "-inf", "nan". Doubles are written in
// their shortest exact form, so a reopened result exports the same files as the run did.
// Version 2 files (the result in the session's own former key names) still open through the
// core reader; version 1 files (a summary of the last result only) too, `result_is_summary`
// then telling the caller that exports need a new run.
//
// "profile" is optional in every version (files without it open with a default section), so
// it needed no new version number.
//
// Plane references are (flight line, plane index) as the detection numbers them; detection is
// deterministic, so they hold for the same options and extrinsics. Written atomically.

#include <QString>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/pipeline/pipeline.h"
#include "core/qa/profile.h"
#include "ui/model/session_types.h"

namespace boresight::ui {

constexpr int kSessionVersion = 3;

struct SessionFile {
  QString manifest_path;
  PipelineOptions options;
  Extrinsics initial;
  ManualAssociations manual;
  std::shared_ptr<const CalibrationResult> result;  // null when none
  std::shared_ptr<const SolverTrace> trace;         // null when none
  bool result_is_summary = false;         // read from a version 1 file: no detail to export from
  std::optional<ProfileSection> profile;  // the profile's section; none in older files
};

// Roles ("lidar", "trajectory", ...) of the files in `recorded` (a result's inputs) whose size
// or SHA-256 differ from `current`, or that `current` lacks: the result was computed from
// other data than the flight now open.
std::vector<std::string> ChangedInputs(const std::vector<InputFile>& recorded,
                                       const std::vector<InputFile>& current);

std::string SessionToJson(const SessionFile& session);
// Throws Error naming `source` and the problem.
SessionFile SessionFromJson(const std::string& text, const std::string& source);

void WriteSessionFile(const QString& path, const SessionFile& session);
SessionFile ReadSessionFile(const QString& path);

}  // namespace boresight::ui

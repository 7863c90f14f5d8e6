#pragma once
// The session file (.bsession.json): everything needed to come back to a calibration.
//
//   {
//     "format": "boresight-session", "version": 1,
//     "manifest": "/abs/path/flight.yaml",          flight manifest the session works on
//     "options": { "planes.distance_threshold_m": "0.07", ... },
//                                                  every PipelineOptionKeys() key, as text
//     "initial_extrinsics": { "roll_deg": 0, "pitch_deg": 0, "yaw_deg": 0,
//                             "x_m": 0, "y_m": 0, "z_m": 0 },
//     "manual_associations": {
//        "groups":   [ [ {"line": 0, "plane": 3}, {"line": 1, "plane": 2} ], ... ],
//        "excluded": [ {"line": 2, "plane": 0} ],
//        "splits":   [ [ {"line": 0, "plane": 1}, {"line": 1, "plane": 4} ] ] },
//     "last_result": { "usable": true, "message": "...",
//                      "initial": {six values}, "estimate": {six values},
//                      "sigma": {six values}, "determined": {six booleans},
//                      "advice": {six sentences}, "rms_before_m": 0.03, "rms_after_m": 0.01,
//                      "sigma0_m": 0.01, "points": 1234, "groups": 12 }   (optional)
//   }
//
// Plane references are (flight line, plane index) as the detection numbers them; detection is
// deterministic, so they hold for the same options and extrinsics. Written atomically.

#include <QString>
#include <memory>
#include <string>

#include "core/pipeline/pipeline.h"

namespace boresight::ui {

struct SessionFile {
  QString manifest_path;
  PipelineOptions options;
  Extrinsics initial;
  ManualAssociations manual;
  std::shared_ptr<const CalibrationResult> result;  // null when none; a summary on reading
};

std::string SessionToJson(const SessionFile& session);
// Throws Error naming `source` and the problem.
SessionFile SessionFromJson(const std::string& text, const std::string& source);

void WriteSessionFile(const QString& path, const SessionFile& session);
SessionFile ReadSessionFile(const QString& path);

}  // namespace boresight::ui

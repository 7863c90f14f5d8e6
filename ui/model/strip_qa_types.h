#pragma once
// Plain data of the strip-alignment QA (core/qa) handed between the worker thread and the
// model: the strip-difference maps and the profiles, with the initial and the calibrated
// extrinsics. Copies or shared pointers to immutable data only (they cross threads).

#include <QMetaType>
#include <memory>
#include <string>
#include <vector>

#include "core/geometry/pose.h"
#include "core/qa/profile.h"
#include "core/qa/strip_difference.h"
#include "core/segmentation/line_cloud.h"

namespace boresight::ui {

struct StripQaRequest {
  int id = 0;  // a newer request supersedes (cancels) this one
  std::shared_ptr<const std::vector<LineCloud>> clouds;
  Extrinsics initial;  // "before": the initial (tuned) extrinsics
  bool has_calibrated = false;
  Extrinsics calibrated;  // "after": the calibration's estimate
  // The calibrated LiDAR time offset minus the manifest's: the calibrated points are posed
  // at it (core/qa, one line at a time) where the clouds' poses differ, s.
  double time_offset_correction_s = 0.0;
  bool compute_map = false;
  StripDifferenceOptions map_options;
  bool compute_profile = false;
  ProfileSection section;
  ProfileOptions profile_options;
};

// What one request computed; parts not asked for are null.
struct StripQaResult {
  int id = 0;
  bool has_calibrated = false;
  std::shared_ptr<const StripDifferenceMap> map_initial;
  std::shared_ptr<const StripDifferenceMap> map_calibrated;  // null without a calibration
  std::shared_ptr<const Profile> profile_initial;
  std::shared_ptr<const Profile> profile_calibrated;  // null without a calibration
  double map_seconds = 0.0;                           // both maps, wall time, s
  double profile_seconds = 0.0;                       // both profiles, wall time, s
};

}  // namespace boresight::ui

Q_DECLARE_METATYPE(boresight::ui::StripQaRequest)
Q_DECLARE_METATYPE(std::shared_ptr<const boresight::ui::StripQaResult>)

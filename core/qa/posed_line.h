#pragma once
// The QA functions' view of a line cloud at another LiDAR time offset: the cloud itself when
// its poses are already taken there, else a re-posed copy (RePoseLineCloud) in `scratch`, one
// line at a time so that a flight's clouds are never held twice.

#include <cmath>

#include "core/segmentation/line_cloud.h"

namespace boresight::qa_internal {

// `correction_s`: the time offset correction to pose at (LineCloud::time_offset_correction_s);
// NaN keeps the cloud's poses.
inline const LineCloud& PosedAt(const LineCloud& cloud, double correction_s, LineCloud* scratch) {
  if (std::isnan(correction_s) || cloud.trajectory == nullptr ||
      correction_s == cloud.time_offset_correction_s) {
    return cloud;
  }
  *scratch = cloud;
  RePoseLineCloud(scratch, correction_s);
  return *scratch;
}

}  // namespace boresight::qa_internal

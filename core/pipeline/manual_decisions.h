#pragma once
// The user's manual plane decisions (the desktop app's Planes menu), display-free: editing a
// ManualAssociations, and carrying decisions from one detection of a flight to another. Detect
// planes shows the calibration's first round, per beam group of each line; manual decisions name
// planes of whole lines. A decision taken on a beam group's plane is kept as a footprint of
// that plane and applied, once the planes are detected per whole line, to the whole-line plane
// that covers it (MatchPlane).

#include <vector>

#include "core/geometry/pose.h"
#include "core/planes/plane_association.h"
#include "core/planes/plane_detection.h"
#include "core/segmentation/line_cloud.h"

namespace boresight {

// --- editing -------------------------------------------------------------------------------
// Each keeps the decisions consistent: a plane is in at most one manual group, an excluded
// plane in none, and groups of fewer than two planes are dropped.

// `plane` joins the group whose members are `group_members` (the association's group it was
// added to): it leaves its manual group and its exclusion, and the manual groups holding any
// of the members fold into one with them.
void AddPlaneToGroup(ManualAssociations* manual, const PlaneRef& plane,
                     const std::vector<PlaneRef>& group_members);
// `planes` (two or more) become one manual group, leaving the groups they were in.
void GroupPlanes(ManualAssociations* manual, std::vector<PlaneRef> planes);
// The members of a group are kept apart from now on (their manual groups are dropped).
void SplitPlanes(ManualAssociations* manual, std::vector<PlaneRef> members);
// `plane` leaves its manual group and is excluded from the association.
void ExcludePlane(ManualAssociations* manual, const PlaneRef& plane);

// --- carrying decisions across detections ----------------------------------------------------
// One detected plane with what is needed to find it again: its flight line and its points
// (point_indices into that line's cloud).
struct PlaneFootprint {
  int flight_line = -1;
  DetectedPlane plane;  // as detected (line_id may be a beam group's sub-cloud id)
};

// A manual decision waiting for the planes of whole lines.
struct PendingDecision {
  enum class Kind { kExclude, kAddToGroup, kGroup, kSplit };
  Kind kind = Kind::kExclude;
  // kExclude, kAddToGroup: the picked plane; kGroup: the picked planes; kSplit: the members
  // of the group to split.
  std::vector<PlaneFootprint> planes;
  std::vector<PlaneFootprint> group;  // kAddToGroup: the members of the group it joins
};

struct PlaneMatchOptions {
  double max_distance_m = 0.2;        // of a footprint point from the candidate plane, m
  double bounds_margin_m = 0.5;       // the candidate's bounding box grown by this, m
  double max_normal_angle_deg = 5.0;  // between the footprint's and the candidate's normals
  double min_covered_fraction = 0.5;  // of the footprint's points, on the candidate
  std::size_t max_points = 2000;      // footprint points tested (evenly spread)
};

// The index into `candidates` (planes detected per whole line with `extrinsics`: line_id is
// the flight line, normals and bounds in the local frame) of the plane that covers the
// footprint: of its flight line, within the normal angle, holding the largest share of the
// footprint's points of `cloud` (georeferenced with `extrinsics`) within max_distance_m and
// inside its grown bounds, and at least min_covered_fraction of them. -1 when none does.
int MatchPlane(const PlaneFootprint& footprint, const LineCloud& cloud,
               const Extrinsics& extrinsics, const std::vector<DetectedPlane>& candidates,
               const PlaneMatchOptions& options = {});

}  // namespace boresight

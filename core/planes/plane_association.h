#pragma once
// Association of the same physical plane across flight lines (thesis 4.5): by the angle
// between normals and the distance between the planes (each plane's centroid to the other
// plane, which unlike the distance to the origin does not grow with the distance from the
// origin), with overlapping extents. Mutual best matches between every pair of lines are
// joined into groups; a plane seen in only one line is dropped. Manual associations from the
// user take precedence.
//
// "Lines" are the planes' line_id, which may name parts of flight lines (the pipeline detects
// per beam group of a flight line in its first rounds). Given which flight line each line_id
// belongs to, matching still links planes of different parts of one flight line, but a group
// survives only with planes of min_lines_per_group distinct FLIGHT lines.

#include <string>
#include <vector>

#include "core/planes/plane_detection.h"

namespace boresight {

struct AssociationOptions {
  double max_normal_angle_deg = 3.0;  // between the normals of two planes, deg
  double max_distance_m = 0.5;        // mean centroid-to-other-plane distance, m
  double extent_margin_m = 2.0;       // bounding boxes must overlap when grown by this, m
  int min_lines_per_group = 2;        // groups seen in fewer (flight) lines are dropped

  void Check() const;
};

// A plane of one line: (line_id, plane_index) as in DetectedPlane.
struct PlaneRef {
  int line_id = 0;
  int plane_index = 0;
  bool operator==(const PlaneRef& o) const {
    return line_id == o.line_id && plane_index == o.plane_index;
  }
  bool operator<(const PlaneRef& o) const {
    return line_id != o.line_id ? line_id < o.line_id : plane_index < o.plane_index;
  }
};

// The user's decisions, applied before (and above) the automatic association.
struct ManualAssociations {
  std::vector<std::vector<PlaneRef>> groups;  // "these planes are one group"
  std::vector<PlaneRef> excluded;             // "exclude this plane"
  std::vector<std::vector<PlaneRef>> splits;  // "split this group": none of these may share a
                                              // group (unless put together in `groups`)
  bool empty() const { return groups.empty() && excluded.empty() && splits.empty(); }
  bool operator==(const ManualAssociations& o) const {
    return groups == o.groups && excluded == o.excluded && splits == o.splits;
  }
  bool operator!=(const ManualAssociations& o) const { return !(*this == o); }
};

struct PlaneGroup {
  int id = 0;                     // 0, 1, ...
  std::vector<PlaneRef> members;  // sorted
  bool manual = false;            // formed from a manual group
  int LineCount() const;          // distinct line ids among the members
  // Distinct flight lines among the members; `flight_line_of` per line_id (empty: identity).
  int FlightLineCount(const std::vector<int>& flight_line_of) const;
};

struct AssociationResult {
  std::vector<PlaneGroup> groups;
  std::vector<PlaneRef> dropped;  // planes in no group (seen in one flight line only, or excluded)
  std::string BriefReport() const;
};

// `planes`: all detected planes of all lines. `flight_line_of`: per line_id (0 ..), the flight
// line it is part of; empty = every line_id is a flight line of its own. Throws Error if a
// manual reference names a plane that does not exist, or a line_id is not in a non-empty
// `flight_line_of`.
AssociationResult AssociatePlanes(const std::vector<DetectedPlane>& planes,
                                  const AssociationOptions& options,
                                  const ManualAssociations& manual = {},
                                  const std::vector<int>& flight_line_of = {});

// Angle between plane normals, ignoring their signs, deg.
double NormalAngleDeg(const DetectedPlane& a, const DetectedPlane& b);
// Mean of |a(centroid b)| and |b(centroid a)|, m.
double PlaneSeparationM(const DetectedPlane& a, const DetectedPlane& b);

// Re-detection (next outer iteration) renumbers planes. This maps manual references from the
// previous planes to the new ones by shared point indices (a new plane inherits the reference
// of the previous plane of the same line it shares most points with, if > half its points).
ManualAssociations TranslateManualAssociations(const ManualAssociations& manual,
                                               const std::vector<DetectedPlane>& previous,
                                               const std::vector<DetectedPlane>& current);

}  // namespace boresight

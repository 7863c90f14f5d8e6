#pragma once
// Trajectories as pose text files in a local frame (robotics exports; the manifest gives the
// geodetic origin of that frame):
//
//   "pose-text"      one pose per line: time x y z qx qy qz qw (the TUM layout): position in
//                    the local ENU frame, m, and the unit quaternion of local_from_body.
//   "pose-3x4-text"  one pose per line: stamp r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz,
//                    the row-major 3x4 [R | t] of local_from_body (the PJLab lidar2imu
//                    layout, poses relative to the first). The stamp is a number of seconds or
//                    a clock time YYYY-MM-DD-HH-MM-SS-mmm (as the PJLab sweep names are).
//
// Values are separated by blanks, tabs or commas; '#' and '%' start comment lines; blank lines
// are skipped. Numeric times are in options.time_system (Unix seconds, UTC; or GPS seconds of
// week); clock times are options.utc_offset_h ahead of UTC. The body frame is the file's own
// (the initial extrinsics are relative to it). The poses become NavRecords through the local
// frame: position = the frame's geodetic point, attitude = the rotation from the NED frame there.
// Velocities and angular rates come from the poses (DeriveMotionFromPoses).
//
// Errors name the file, the line and the problem (too few values, not a number, a rotation
// that is not orthonormal, a quaternion that is not of unit length, times that do not strictly
// increase, no records).

#include <string>
#include <vector>

#include "core/geometry/geodesy.h"
#include "core/nav/nav_record.h"
#include "core/nav/trajectory.h"
#include "core/util/gps_time.h"

namespace boresight {

struct PoseTextOptions {
  bool three_by_four = false;                  // false: "pose-text"; true: "pose-3x4-text"
  TimeSystem time_system = TimeSystem::kUnix;  // numeric times
  double utc_offset_h = 0.0;                   // clock-time stamps: local clock minus UTC, h
  int leap_seconds = 18;                       // GPS - UTC, s
};

// Reads the poses of `path`, their positions in `frame` (ENU at its origin). Throws Error.
std::vector<NavRecord> ReadPoseText(const std::string& path, const PoseTextOptions& options,
                                    const LocalTangentFrame& frame);

// The NavRecord of a pose in `frame` (ENU at its origin): position = the frame's geodetic
// point, attitude = local_from_body seen from the NED frame there; velocities zero.
NavRecord NavRecordFromLocalPose(double time_gps_sow, const Rigid3d& local_from_body,
                                 const LocalTangentFrame& frame);

// Fills each record's NED velocity and body angular rate from the poses 0.25 s either side
// (the neighbours when the records are sparser): flight-line segmentation needs the speed, and
// the time-offset solve the motion. `frame`: the local frame the poses were given in.
void DeriveMotionFromPoses(std::vector<NavRecord>* records, const LocalTangentFrame& frame);

// Writes `trajectory` as "pose-text" in its own local frame, times in `time_system` (Unix:
// the GPS week `gps_week` and the leap seconds place them). Throws Error.
void WritePoseText(const std::string& path, const Trajectory& trajectory, TimeSystem time_system,
                   int gps_week, int leap_seconds);

}  // namespace boresight

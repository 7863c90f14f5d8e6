#pragma once
// An INS trajectory in the flight's local ENU frame, with pose interpolation at any time.
//
// Each record's pose is precomputed as local_from_body (LocalTangentFrame::LocalFromBody:
// the record's NED attitude, the rotation from the NED frame at its position to the local
// frame, and its position in the local frame). Between records:
//   position  : linear in the local Cartesian frame,
//   attitude  : slerp of the unit quaternions of local_from_body (shortest arc, so heading
//               wrapping at +-180 deg is handled: nothing is interpolated as an angle).
// At a record's own time the record's precomputed pose is returned exactly.
//
// Thread-safety: a Trajectory is immutable after construction; const queries may run on
// any number of threads. A Cursor is a small per-thread object.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/geodesy.h"
#include "core/geometry/pose.h"
#include "core/nav/nav_record.h"

namespace boresight {

// Where the local frame's origin goes when the caller does not give one.
enum class TrajectoryOrigin {
  kCentre,       // middle of the latitude/longitude/height extent of the records
  kFirstRecord,  // position of the first record
};

struct TrajectoryOptions {
  TrajectoryOrigin origin = TrajectoryOrigin::kCentre;  // used when no frame is given
  // Longest interval between records that is interpolated across, s. Times inside a longer
  // gap (an INS outage, a cut file) are not covered: Contains() is false there and pose
  // queries throw, rather than inventing a pose.
  double max_gap_s = 0.5;
  void Check() const;  // throws Error explaining a bad option
};

// local_from_body as its unit quaternion and translation, without the rotation matrix.
struct QuaternionPose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();
};

class Trajectory {
 public:
  // An empty trajectory (size() == 0); every time query throws.
  Trajectory();
  // `records`: at least 2, strictly increasing finite times. `source_name` (usually the
  // file's path) is named in error messages. Throws Error for bad records.
  Trajectory(std::vector<NavRecord> records, std::string source_name,
             TrajectoryOrigin origin = TrajectoryOrigin::kCentre);
  Trajectory(std::vector<NavRecord> records, std::string source_name,
             const TrajectoryOptions& options);
  // Same, with the caller's local frame (options.origin is then unused).
  Trajectory(std::vector<NavRecord> records, std::string source_name,
             const LocalTangentFrame& frame, const TrajectoryOptions& options = {});

  // Centre of the records' latitude, longitude and height extents. Throws for no records.
  static Geodetic CentreOf(const std::vector<NavRecord>& records);

  bool empty() const { return records_.empty(); }
  std::size_t size() const { return records_.size(); }
  const std::vector<NavRecord>& records() const { return records_; }
  const NavRecord& record(std::size_t i) const { return records_[i]; }
  const LocalTangentFrame& frame() const { return frame_; }
  const std::string& source_name() const { return source_name_; }

  // Per-record values (i < size()).
  double time(std::size_t i) const { return records_[i].time_gps_sow; }
  double heading_rad(std::size_t i) const { return records_[i].heading_rad; }     // true heading
  double height_m(std::size_t i) const { return records_[i].position.height_m; }  // ellipsoidal
  const Rigid3d& local_from_body(std::size_t i) const { return local_from_body_[i]; }
  const Eigen::Vector3d& position_in_local_m(std::size_t i) const {
    return local_from_body_[i].translation;
  }

  double start_time() const;  // GPS seconds of week of the first record
  double end_time() const;    // ... of the last record
  double duration_s() const { return empty() ? 0.0 : end_time() - start_time(); }
  // True for start_time() <= t <= end_time(), outside the gaps.
  bool Contains(double time_gps_sow) const {
    return !empty() && time_gps_sow >= times_.front() && time_gps_sow <= times_.back() &&
           (gaps_.empty() || !InGap(time_gps_sow));
  }
  // Record intervals longer than options.max_gap_s, as (start, end) times; times strictly
  // between them are not covered.
  const std::vector<std::pair<double, double>>& gaps() const { return gaps_; }
  bool InGap(double time_gps_sow) const;
  const TrajectoryOptions& options() const { return options_; }

  // Interpolated pose at `time_gps_sow` (bucket index, then a short search). Throws Error naming
  // the source, the time and the valid span when the time is outside it, in a gap, or not
  // finite.
  Rigid3d LocalFromBodyAt(double time_gps_sow) const;

  // The body's motion at `time_gps_sow`: what moves a point when its time shifts by dt,
  //   local_from_body(t + dt) ~ (R (I + dt [angular_rate_body]x), p + dt velocity_local).
  // From the records' velocities and angular rates (linear between records) when the source
  // has them; what it lacks (all zero in the file: e.g. an export with velocities but no
  // rates) from differences of the poses 0.05 s either side.
  // Throws Error as LocalFromBodyAt does.
  struct Motion {
    Eigen::Vector3d velocity_local_mps = Eigen::Vector3d::Zero();       // local frame, m/s
    Eigen::Vector3d angular_rate_body_radps = Eigen::Vector3d::Zero();  // body frame, rad/s
  };
  Motion MotionAt(double time_gps_sow) const;
  // True when the records carry velocities or angular rates (MotionAt interpolates them).
  bool has_recorded_motion() const { return has_recorded_velocity_ || has_recorded_rates_; }

  // Index k of the interval [time(k), time(k+1)] holding t (k <= size() - 2); gaps are not
  // checked. Throws Error for times outside the span.
  std::size_t IntervalAt(double time_gps_sow) const;

  // Fast pose queries for (mostly) increasing times: remembers the last interval and steps
  // forward from it; falls back to the index search for jumps and backward queries. Results are
  // identical to Trajectory::LocalFromBodyAt. Keeps a reference: the trajectory must outlive
  // it.
  class Cursor {
   public:
    explicit Cursor(const Trajectory& trajectory) : trajectory_(&trajectory) {}
    Rigid3d LocalFromBodyAt(double time_gps_sow) { return LocalPoseAt(time_gps_sow).pose; }
    // The same pose with the quaternion the interpolation made it from.
    PoseWithQuaternion LocalPoseAt(double time_gps_sow);
    // Only that quaternion and the translation (the same bits), without the rotation matrix:
    // for a caller that stores the quaternion (re-posing a line cloud).
    QuaternionPose LocalQuaternionPoseAt(double time_gps_sow);

   private:
    // The interval holding the time (throws outside the span), remembered.
    std::size_t IntervalFor(double time_gps_sow);

    const Trajectory* trajectory_;
    std::size_t interval_ = 0;
  };

  // One-line summary: records, span, rate, source.
  std::string BriefReport() const;

 private:
  // Interpolation data per record (structure of arrays would not be faster here: one query
  // touches two neighbouring nodes).
  struct Node {
    double quaternion_wxyz[4];  // of local_from_body, sign chosen so dot(q_k, q_{k+1}) >= 0
    double inverse_dt = 0.0;    // 1 / (t_{k+1} - t_k), s^-1; 0 for the last record
    double omega_rad = 0.0;     // angle between q_k and q_{k+1} (half the rotation angle)
    double inverse_sin_omega = 0.0;
    bool gap_to_next = false;  // the interval to the next record is a gap
  };

  void Build();
  [[noreturn]] void ThrowOutside(double time_gps_sow) const;
  [[noreturn]] void ThrowInGap(std::size_t k, double time_gps_sow) const;
  PoseWithQuaternion Interpolate(std::size_t k, double time_gps_sow) const;
  QuaternionPose InterpolateQuaternion(std::size_t k, double time_gps_sow) const;

  std::vector<NavRecord> records_;
  std::vector<Eigen::Vector3d> velocity_local_mps_;  // per record, local frame
  bool has_recorded_velocity_ = false;               // some record has a non-zero velocity
  bool has_recorded_rates_ = false;                  // some record has a non-zero angular rate
  std::string source_name_;
  TrajectoryOptions options_;
  std::vector<std::pair<double, double>> gaps_;
  LocalTangentFrame frame_;
  std::vector<double> times_;  // copy of record times: dense for searching
  // Search index: bucket b covers [t0 + b / bucket_rate_, t0 + (b + 1) / bucket_rate_) and
  // holds the interval that contains its start time.
  std::vector<std::uint32_t> bucket_interval_;
  double bucket_rate_ = 0.0;  // buckets per second
  std::vector<Rigid3d> local_from_body_;
  std::vector<Node> nodes_;
};

}  // namespace boresight

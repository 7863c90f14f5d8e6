#pragma once
// The points of one flight line, each with its own pose, and georeferencing them with a given
// body_from_lidar (thesis section 4.3):
//   p_local = local_from_body(t) * (body_from_lidar * p_lidar)
//
// A line cloud is built once by streaming over the line's raw points and keeping one raw point
// per voxel (in the local frame, with the initial extrinsics). Kept points are raw
// measurements with their own interpolated pose, never averages, so they can be
// re-georeferenced exactly with any other extrinsics. Memory is per voxel, not per raw point.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/geometry/pose.h"
#include "core/lidar/lidar_point.h"
#include "core/nav/trajectory.h"
#include "core/segmentation/flight_lines.h"
#include "core/segmentation/voxel_index.h"
#include "core/util/memory.h"
#include "core/util/parallel.h"
#include "core/util/progress.h"

namespace boresight {

// local_from_body's rotation stored as a single-precision unit quaternion (16 bytes), its sign
// chosen so that w >= 0 (q and -q are the same rotation: stored this way, a rotation has one
// form whichever sign it came with). Read back in double and renormalised: the rotation is
// within ~1e-7 rad (2e-5 m at 100 m range) of the one stored.
class CompactRotation {
 public:
  CompactRotation() = default;
  CompactRotation(const Eigen::Quaterniond& q) { *this = q; }  // NOLINT: implicit by design
  CompactRotation& operator=(const Eigen::Quaterniond& q) {
    SetFromUnitQuaternion(q.normalized());
    return *this;
  }
  // A quaternion already unit to ~1e-16 (a trajectory's interpolation, or a matrix's, is;
  // single precision is 6e-8), stored without renormalising: the posing pass stores one per
  // kept point.
  void SetFromUnitQuaternion(const Eigen::Quaterniond& q) {
    const double sign = q.w() < 0.0 ? -1.0 : 1.0;
    wxyz_[0] = static_cast<float>(sign * q.w());
    wxyz_[1] = static_cast<float>(sign * q.x());
    wxyz_[2] = static_cast<float>(sign * q.y());
    wxyz_[3] = static_cast<float>(sign * q.z());
  }
  Eigen::Quaterniond quaternion() const {
    // One division for the norm and four products (Eigen's normalized() divides each of the
    // four; georeferencing a line is about a tenth faster so).
    const double w = wxyz_[0], x = wxyz_[1], y = wxyz_[2], z = wxyz_[3];
    const double squared_norm = w * w + x * x + y * y + z * z;
    if (!(squared_norm > 0.0)) return Eigen::Quaterniond(w, x, y, z);
    const double inverse_norm = 1.0 / std::sqrt(squared_norm);
    return Eigen::Quaterniond(w * inverse_norm, x * inverse_norm, y * inverse_norm,
                              z * inverse_norm);
  }
  Eigen::Matrix3d toRotationMatrix() const { return quaternion().toRotationMatrix(); }
  bool operator==(const CompactRotation& o) const {
    return wxyz_[0] == o.wxyz_[0] && wxyz_[1] == o.wxyz_[1] && wxyz_[2] == o.wxyz_[2] &&
           wxyz_[3] == o.wxyz_[3];
  }

 private:
  float wxyz_[4] = {1.0f, 0.0f, 0.0f, 0.0f};
};

// local_from_body's translation (the INS position in the flight's local frame) stored in
// single precision (12 bytes); converts to and from Eigen::Vector3d. Resolution: 0.06 mm at
// 1 km from the local origin (the flight's centre), 1 mm at 16 km.
class CompactTranslation {
 public:
  CompactTranslation() = default;
  CompactTranslation(const Eigen::Vector3d& t) { *this = t; }  // NOLINT: implicit by design
  CompactTranslation& operator=(const Eigen::Vector3d& t) {
    xyz_ = t.cast<float>();
    return *this;
  }
  Eigen::Vector3d vector() const { return xyz_.cast<double>(); }
  operator Eigen::Vector3d() const { return vector(); }  // NOLINT: implicit by design
  bool operator==(const CompactTranslation& o) const { return xyz_ == o.xyz_; }

 private:
  Eigen::Vector3f xyz_ = Eigen::Vector3f::Zero();
};

// One raw LiDAR return with the INS pose at its time (48 bytes: a line cloud holds millions).
// All georeferencing arithmetic is in double; only the storage is single precision.
struct PosedPoint {
  CompactRotation local_from_body_rotation;
  CompactTranslation local_from_body_translation_m;
  Eigen::Vector3f point_in_lidar_m = Eigen::Vector3f::Zero();
  float time_since_line_start_s = 0.0f;  // s after FlightLine::begin_time_gps_sow
  std::uint8_t intensity = 0;
  std::uint8_t laser_id = 0;
};

struct LineCloudOptions {
  double voxel_size_m = 0.2;         // one raw point kept per voxel (local frame); 0 keeps all
  double min_range_m = 1.0;          // closer returns (the airframe) are dropped, m
  double max_range_m = 200.0;        // farther returns are dropped, m
  std::size_t max_points = 2000000;  // per line, after the voxel grid; 0 = no limit
  // Threads that pose the points of a LiDAR batch (LineCloudBuilder::PoseOnThreads); 0 = one
  // per core, at most kMaxPosingThreads. The clouds are the same bits whatever the count.
  int threads = 0;

  void Check() const;
};
constexpr int kMaxPosingThreads = 4;

struct LineCloud {
  FlightLine line;                  // the line these points belong to
  std::vector<PosedPoint> points;   // in time order
  std::size_t raw_point_count = 0;  // raw returns inside the line's time span
  // Where the poses come from, so that they can be taken again at another LiDAR time offset
  // (RePoseLineCloud) and the body's motion read at each point (null: clouds made without a
  // trajectory; the time offset then cannot be estimated).
  std::shared_ptr<const Trajectory> trajectory;
  // The manifest's time.lidar_time_offset_s, already in the points' times, s.
  double lidar_time_offset_s = 0.0;
  // The further correction the poses are taken at (pose time = point time + this), s.
  double time_offset_correction_s = 0.0;

  // The point's time on the trajectory's base as it is posed now, GPS seconds of week.
  double PoseTimeOf(const PosedPoint& p) const {
    return line.begin_time_gps_sow + p.time_since_line_start_s + time_offset_correction_s;
  }
};

// Takes every point's pose again from cloud->trajectory at its time + `correction_s` (clamped
// to the trajectory's span) and sets time_offset_correction_s. No-op when the correction is
// the current one or the cloud has no trajectory. Point times are stored in single precision
// (a few microseconds), so a re-posed cloud differs from one built at that offset by less than
// 0.1 mm.
void RePoseLineCloud(LineCloud* cloud, double correction_s);
// One point of `cloud` with its pose taken as RePoseLineCloud takes it at `correction_s` (the
// same bits); `cursor` runs on cloud.trajectory (which must not be null).
PosedPoint RePosedPoint(const LineCloud& cloud, const PosedPoint& point, double correction_s,
                        Trajectory::Cursor* cursor);

// Returns local_from_body at a GPS time (seconds of week), with its rotation's quaternion
// (Trajectory::Cursor::LocalPoseAt; a function that returns a Rigid3d gets the quaternion
// converted from its matrix). Called with non-decreasing times, so implementations may keep a
// sequential cursor. Must throw Error outside its time span.
using PoseAtTime = std::function<PoseWithQuaternion(double time_gps_sow)>;

// Builds the clouds of several lines in one pass over raw points that come in any order (a
// recording streamed from its reader): each point is routed by its time to the line whose
// span holds it (other points are dropped at once and only counted), posed, and put into its
// line's voxel grid. A voxel keeps its earliest point (equal times: the one added first), and
// Finish() returns each line's points in time order, so the clouds are exactly those
// BuildLineCloud makes from the same points sorted by time (stable), whatever their order
// here. Memory grows with the kept voxels, not with the raw points (BytesUsed()).
// Not thread-safe; one builder per thread.
class LineCloudBuilder {
 public:
  // `lines` in time order, spans not overlapping (throws Error otherwise). `local_from_body_at`
  // is called with the kept points' times in the order they come (mostly increasing for a
  // streamed recording); the voxel grid is laid out with `initial_body_from_lidar`.
  LineCloudBuilder(std::vector<FlightLine> lines, PoseAtTime local_from_body_at,
                   const Rigid3d& initial_body_from_lidar, const LineCloudOptions& options);
  ~LineCloudBuilder();
  LineCloudBuilder(const LineCloudBuilder&) = delete;
  LineCloudBuilder& operator=(const LineCloudBuilder&) = delete;

  void Add(const LidarPoint& point);
  // A batch: with PoseOnThreads, the poses of its points in the lines are taken on several
  // threads, and the points go into the grids in order, as Add(point) puts them, while the
  // next batch is posed (in the next Add, or in FinishLinesBefore when it finishes a line, or
  // in Finish).
  void Add(const LidarPoint* begin, const LidarPoint* end);
  // Poses batches on options.threads threads (0: one per core, at most kMaxPosingThreads),
  // each with a pose function of its own from `make_pose` (a trajectory cursor is one per
  // thread). Without it, one thread.
  void PoseOnThreads(const std::function<PoseAtTime()>& make_pose);

  // Finishes now the lines that end before `time_gps_sow`: their clouds are made as Finish()
  // makes them (thinned) and their build state is freed, so a long flight holds one line's
  // unthinned points at a time. A point that comes later for a finished line is dropped and
  // counted (late_points()); the streamed recording must be in time order up to the lag the
  // caller leaves between the points it has seen and `time_gps_sow`.
  void FinishLinesBefore(double time_gps_sow);

  std::uint64_t points_added() const { return points_added_; }
  std::uint64_t points_outside_lines() const { return points_outside_lines_; }
  std::uint64_t late_points() const { return late_points_; }  // for lines finished early
  // Over all lines, so far (with PoseOnThreads, but for the last batch).
  std::size_t kept_points() const;
  // Bytes held now: the kept points written so far (reserved pages not yet written hold no
  // memory) and the voxel indices (with their spare capacity).
  std::size_t BytesUsed() const;

  // One cloud per line, in the constructor's line order (line.point_count = raw_point_count =
  // the points added inside the line's span), points in time order, each cloud thinned to
  // options.max_points as BuildLineCloud does. The builder is empty afterwards.
  std::vector<LineCloud> Finish();

 private:
  struct LineState;
  // Counts the point and finds its line's state: null outside the lines and for a line
  // already finished (a late point).
  LineState* Route(const LidarPoint& point);
  void AddToLine(LineState& state, const LidarPoint& point);
  // AddToLine in steps: Admit counts the point (the first of a line takes a spare index) and says
  // whether its range keeps it; MakePoint and VoxelOf make its posed point and voxel key (any
  // thread); Insert puts it into the grid, calling make_point() only if it is kept.
  struct Prepared {
    PosedPoint point;
    std::uint64_t voxel = 0;
    double time_gps_sow = 0.0;
    LineState* state = nullptr;
  };
  // Puts prepared[0, count) into their grids, in order.
  void InsertPrepared(const std::vector<Prepared>& prepared, std::size_t count);
  // Inserts the batch posed by the last Add(batch) on threads, if it has not been.
  void InsertPending();
  bool Admit(LineState& state, const LidarPoint& point);
  PosedPoint MakePoint(const LineState& state, const LidarPoint& point,
                       const PoseWithQuaternion& pose) const;
  std::uint64_t VoxelOf(const LidarPoint& point, const Rigid3d& pose) const;
  // `slot`: the point's voxel in state.voxels (VoxelIndex::Locate; unused without voxels).
  template <typename MakePointFn>
  void Insert(LineState& state, double time_gps_sow, std::size_t slot,
              const MakePointFn& make_point);
  int LineOf(double time_gps_sow);
  LineCloud FinishLine(LineState& state);
  // The room a line's kept points are first given (see LineState).
  std::size_t FirstCapacity(const FlightLine& line) const;

  std::vector<FlightLine> lines_;                   // for routing
  std::vector<std::unique_ptr<LineState>> states_;  // per line; null once finished
  // Finished lines' voxel indices and time buffers, emptied, for the lines still to start.
  struct SpareBuffers {
    VoxelIndex voxels;
    std::vector<double> times;
  };
  std::vector<SpareBuffers> spare_buffers_;
  double kept_per_s_ = 0.0;          // the most kept points per second of span of a finished line
  std::vector<LineCloud> finished_;  // per line, once finished early
  std::vector<double> begin_times_;  // per line, for routing
  PoseAtTime local_from_body_at_;
  std::vector<PoseAtTime> helper_poses_;  // one per extra posing thread (PoseOnThreads)
  std::unique_ptr<ThreadPool> pool_;      // the posing threads (PoseOnThreads)
  // Faults in the kept points' pages ahead of them (PoseOnThreads; a thread of its own).
  // Declared after the states, so that it stops before their buffers go.
  std::unique_ptr<PagePopulator> populator_;
  // Add(batch)'s scratch, kept between batches (fresh pages per batch cost more than posing).
  std::vector<std::pair<const LidarPoint*, LineState*>> admitted_;
  // Two batches' posed points: with posing threads, the last batch's wait in
  // prepared_[pending_buffer_] (pending_count_ of them) while the next one is posed.
  std::vector<Prepared> prepared_[2];
  int pending_buffer_ = 0;
  std::size_t pending_count_ = 0;
  Rigid3d initial_body_from_lidar_;
  LineCloudOptions options_;
  int last_line_ = 0;  // routing hint
  std::uint64_t points_added_ = 0;
  std::uint64_t points_outside_lines_ = 0;
  std::uint64_t late_points_ = 0;
};

// Bytes of a cloud's points (size; capacity beyond it that was never written holds no memory).
std::size_t LineCloudBytes(const LineCloud& cloud);

// Builds the cloud of one line from time-sorted raw points [begin, end) (a LineCloudBuilder
// over one line; raw_point_count = end - begin). The voxel grid is laid out with
// `initial_body_from_lidar`. Polls `progress` for cancellation (throws Cancelled).
LineCloud BuildLineCloud(const FlightLine& line, const LidarPoint* begin, const LidarPoint* end,
                         const PoseAtTime& local_from_body_at,
                         const Rigid3d& initial_body_from_lidar, const LineCloudOptions& options,
                         ProgressSink* progress = nullptr);

// p_local for every point (double). Fast: ~10 ns per point. `out` is resized.
void GeoreferenceLine(const LineCloud& cloud, const Rigid3d& body_from_lidar,
                      std::vector<Eigen::Vector3d>* points_in_local_m);
// The same into floats relative to `origin_in_local_m` (for display; keep the origin near the
// data so floats keep millimetres). Every `stride`-th point only (stride >= 1).
void GeoreferenceLineForDisplay(const LineCloud& cloud, const Rigid3d& body_from_lidar,
                                const Eigen::Vector3d& origin_in_local_m, std::size_t stride,
                                std::vector<Eigen::Vector3f>* points_m);
// ... into out[0, DisplayPointCount(cloud, stride)) (the caller sizes it), so that the lines
// of a display can be filled side by side.
std::size_t DisplayPointCount(const LineCloud& cloud, std::size_t stride);
void GeoreferenceLineForDisplay(const LineCloud& cloud, const Rigid3d& body_from_lidar,
                                const Eigen::Vector3d& origin_in_local_m, std::size_t stride,
                                Eigen::Vector3f* out);
// One point.
inline Eigen::Vector3d GeoreferencePoint(const PosedPoint& p, const Rigid3d& body_from_lidar) {
  return p.local_from_body_rotation.toRotationMatrix() *
             (body_from_lidar * p.point_in_lidar_m.cast<double>()) +
         p.local_from_body_translation_m.vector();
}

}  // namespace boresight

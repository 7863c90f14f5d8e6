#include "core/segmentation/line_cloud.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include "core/segmentation/voxel_index.h"
#include "core/util/error.h"
#include "core/util/memory.h"
#include "core/util/parallel.h"

namespace boresight {

// A line's kept points are stored where its cloud will hold them: the vector is reserved at
// the first point to the point budget (max_points) or, once a line has finished, to what the
// densest line so far would keep over this one's span, whichever is larger; so it mostly never
// moves while the line grows (reserved pages that are never written hold no memory), and a
// line within the budget hands its vector over as it is. Beyond that it grows to what its rate
// so far needs to its end.
struct LineCloudBuilder::LineState {
  LineCloud cloud;  // the line and its raw count; Finish() fills the points
  VoxelIndex voxels;
  std::vector<PosedPoint> points;    // kept points, in arrival order
  std::vector<double> times;         // exact time of each, s
  std::vector<std::uint64_t> order;  // arrival rank of each kept point, once out of order
  bool in_order = true;              // every point so far came at or after the previous one
  double last_time = -std::numeric_limits<double>::infinity();
  std::uint64_t arrivals = 0;  // points posed so far

  std::size_t kept() const { return points.size(); }
  std::size_t populated_bytes = 0;  // of points' buffer, asked of the populator so far

  // With a populator, the pages a few MiB ahead of the last point are faulted in on its
  // thread (fresh pages had been a third of the pass's critical path).
  // `first_capacity`: the room the first point reserves.
  void Append(const PosedPoint& q, double t, std::size_t first_capacity, PagePopulator* populator) {
    if (points.size() == points.capacity()) {
      if (populator != nullptr) populator->Wait();  // the old buffer goes
      Reserve(points.empty() ? std::max<std::size_t>(first_capacity, 1024) : GrownCapacity(t));
      populated_bytes = 0;
    }
    points.push_back(q);
    times.push_back(t);
    if (populator == nullptr) return;
    constexpr std::size_t kChunkBytes = std::size_t{4} << 20, kAheadBytes = std::size_t{8} << 20;
    const std::size_t written = points.size() * sizeof(PosedPoint);
    const std::size_t capacity = points.capacity() * sizeof(PosedPoint);
    if (written + kAheadBytes > populated_bytes && populated_bytes < capacity) {
      const std::size_t next = std::min(capacity, std::max(populated_bytes, written) + kChunkBytes);
      populator->Populate(reinterpret_cast<char*>(points.data()) + populated_bytes,
                          next - populated_bytes);
      populated_bytes = next;
    }
  }
  // Room for the points to the line's end at their rate so far (and a tenth more), at least
  // twice and at most eight times those so far: a line beyond its budget is copied once, not at
  // every doubling (the copies had been a fifteenth of a ten-minute flight's CPU time).
  std::size_t GrownCapacity(double t) const {
    const double n = static_cast<double>(points.size());
    const double elapsed = t - cloud.line.begin_time_gps_sow;
    const double span = cloud.line.end_time_gps_sow - cloud.line.begin_time_gps_sow;
    if (!(elapsed > 0.0) || !(span > elapsed)) return 2 * points.size();
    return static_cast<std::size_t>(std::clamp(1.1 * n * span / elapsed, 2.0 * n, 8.0 * n));
  }
  // Moves the points into fresh buffers of `capacity`. (The times keep their buffer when it is
  // large enough: a finished line's, recycled.) Ordinary pages, not huge ones: the points are
  // written and read in order, and a huge page's first write cost 0.06-3.3 ns a byte from one
  // run to the next (the kernel compacting memory for it), ordinary pages' 0.5.
  void Reserve(std::size_t capacity) {
    std::vector<PosedPoint> more_points;
    more_points.reserve(capacity);
    more_points.insert(more_points.end(), points.begin(), points.end());
    points.swap(more_points);
    if (times.capacity() < capacity) {
      std::vector<double> more_times;
      more_times.reserve(capacity);
      more_times.insert(more_times.end(), times.begin(), times.end());
      times.swap(more_times);
    }
  }
  std::size_t Bytes() const {
    return voxels.Bytes() + order.capacity() * sizeof(std::uint64_t) +
           points.size() * sizeof(PosedPoint) + times.size() * sizeof(double);
  }
};

LineCloudBuilder::LineCloudBuilder(std::vector<FlightLine> lines, PoseAtTime local_from_body_at,
                                   const Rigid3d& initial_body_from_lidar,
                                   const LineCloudOptions& options)
    : lines_(std::move(lines)),
      local_from_body_at_(std::move(local_from_body_at)),
      initial_body_from_lidar_(initial_body_from_lidar),
      options_(options) {
  options_.Check();
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    Require(lines_[i].begin_time_gps_sow <= lines_[i].end_time_gps_sow,
            "line clouds: flight line " + std::to_string(lines_[i].id) + " ends before it begins");
    Require(i == 0 || lines_[i].begin_time_gps_sow > lines_[i - 1].end_time_gps_sow,
            "line clouds: flight lines must be in time order without overlaps (line " +
                std::to_string(lines_[i].id) + ")");
    auto state = std::make_unique<LineState>();
    state->cloud.line = lines_[i];
    begin_times_.push_back(lines_[i].begin_time_gps_sow);
    states_.push_back(std::move(state));
  }
  finished_.resize(lines_.size());
}

LineCloudBuilder::~LineCloudBuilder() = default;

int LineCloudBuilder::LineOf(double t) {
  if (lines_.empty()) return -1;
  if (lines_[last_line_].Contains(t)) return last_line_;
  const auto it = std::upper_bound(begin_times_.begin(), begin_times_.end(), t);
  if (it == begin_times_.begin()) return -1;
  const int k = static_cast<int>(it - begin_times_.begin()) - 1;
  if (!lines_[k].Contains(t)) return -1;
  last_line_ = k;
  return k;
}

LineCloudBuilder::LineState* LineCloudBuilder::Route(const LidarPoint& point) {
  ++points_added_;
  const int line = LineOf(point.time_gps_sow);
  if (line < 0) {
    ++points_outside_lines_;
    return nullptr;
  }
  if (states_[line] == nullptr) ++late_points_;
  return states_[line].get();
}

void LineCloudBuilder::Add(const LidarPoint& point) {
  InsertPending();
  if (LineState* state = Route(point)) AddToLine(*state, point);
}

void LineCloudBuilder::PoseOnThreads(const std::function<PoseAtTime()>& make_pose) {
  pool_.reset();
  pool_ = std::make_unique<ThreadPool>(options_.threads, kMaxPosingThreads);
  helper_poses_.clear();
  for (std::size_t k = 1; k < pool_->size(); ++k) helper_poses_.push_back(make_pose());
  if (helper_poses_.empty()) {
    pool_.reset();
  } else if (populator_ == nullptr) {
    populator_ = std::make_unique<PagePopulator>();
  }
}

void LineCloudBuilder::Add(const LidarPoint* begin, const LidarPoint* end) {
  constexpr std::ptrdiff_t kMinPointsPerThread = 2048;
  const std::ptrdiff_t n = end - begin;
  if (n < 64) {
    for (const LidarPoint* p = begin; p != end; ++p) Add(*p);
    return;
  }
  // Route and admit in order (the counts, the routing hint), pose (on the threads, if there
  // are some and enough points), insert in order with the voxels' slots fetched ahead: each
  // line's grid gets the same insertions as Add(point) makes, in the same order.
  std::vector<std::pair<const LidarPoint*, LineState*>>& admitted = admitted_;
  admitted.clear();
  for (const LidarPoint* p = begin; p != end; ++p) {
    LineState* state = Route(*p);
    if (state != nullptr && Admit(*state, *p)) admitted.emplace_back(p, state);
  }
  std::vector<Prepared>& prepared = prepared_[1 - pending_buffer_];
  if (prepared.size() < admitted.size()) prepared.resize(admitted.size());
  auto prepare = [&](PoseAtTime& pose_at, std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) {
      const LidarPoint& p = *admitted[i].first;
      const PoseWithQuaternion pose = pose_at(p.time_gps_sow);
      prepared[i] = {MakePoint(*admitted[i].second, p, pose), VoxelOf(p, pose.pose), p.time_gps_sow,
                     admitted[i].second};
    }
  };
  if (pool_ == nullptr || n < 2 * kMinPointsPerThread) {
    InsertPending();
    prepare(local_from_body_at_, 0, admitted.size());
    InsertPrepared(prepared, admitted.size());
    return;
  }
  // With threads, a batch is posed while the one before it goes into the grids (one task of
  // the same call, on one thread): posing no longer waits for the inserting, nor the other
  // way round. In more parts than threads, so that a thread that is also reading takes fewer.
  // Each thread poses with its own pose function (a trajectory cursor is one per thread).
  const std::size_t parts = std::min<std::size_t>(
      4 * pool_->size(),
      std::max<std::size_t>(1, admitted.size() / static_cast<std::size_t>(kMinPointsPerThread)));
  const std::size_t first_part = pending_count_ > 0 ? 1 : 0;
  pool_->ForEach(first_part + parts, [&](std::size_t task, std::size_t thread) {
    if (task < first_part) {
      InsertPrepared(prepared_[pending_buffer_], pending_count_);
      return;
    }
    const std::size_t part = task - first_part;
    prepare(thread == 0 ? local_from_body_at_ : helper_poses_[thread - 1],
            admitted.size() * part / parts, admitted.size() * (part + 1) / parts);
  });
  pending_buffer_ = 1 - pending_buffer_;
  pending_count_ = admitted.size();
}

void LineCloudBuilder::InsertPrepared(const std::vector<Prepared>& prepared, std::size_t count) {
  // The voxel index is far larger than the cache: each point's brick is looked up in the table
  // a few points ahead (its table slot fetched further ahead still), and its voxel's slot
  // fetched while the points before it go in.
  constexpr std::size_t kTableAhead = 16, kSlotAhead = 8;
  const bool voxels = options_.voxel_size_m > 0;
  std::array<std::size_t, kSlotAhead> slots{};  // ring: the located slots of [i, i + kSlotAhead)
  auto locate = [&](std::size_t j) {
    VoxelIndex& index = prepared[j].state->voxels;
    slots[j % kSlotAhead] = index.Locate(prepared[j].voxel);
    index.PrefetchSlot(slots[j % kSlotAhead]);
  };
  if (voxels) {
    for (std::size_t j = 0; j < std::min(count, kSlotAhead); ++j) locate(j);
  }
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t slot = slots[i % kSlotAhead];
    if (voxels) {
      if (i + kTableAhead < count) {
        prepared[i + kTableAhead].state->voxels.Prefetch(prepared[i + kTableAhead].voxel);
      }
      if (i + kSlotAhead < count) locate(i + kSlotAhead);
    }
    Insert(*prepared[i].state, prepared[i].time_gps_sow, slot, [&] { return prepared[i].point; });
  }
}

void LineCloudBuilder::InsertPending() {
  if (pending_count_ == 0) return;
  InsertPrepared(prepared_[pending_buffer_], pending_count_);
  pending_count_ = 0;
}

void LineCloudBuilder::FinishLinesBefore(double time_gps_sow) {
  for (std::size_t i = 0; i < lines_.size() && lines_[i].end_time_gps_sow < time_gps_sow; ++i) {
    if (states_[i] == nullptr) continue;
    InsertPending();  // only when a line is finished, so that batches keep overlapping
    finished_[i] = FinishLine(*states_[i]);
    states_[i].reset();
  }
}

void LineCloudBuilder::AddToLine(LineState& state, const LidarPoint& p) {
  if (!Admit(state, p)) return;
  const PoseWithQuaternion pose = local_from_body_at_(p.time_gps_sow);
  const std::size_t slot =
      options_.voxel_size_m > 0 ? state.voxels.Locate(VoxelOf(p, pose.pose)) : 0;
  // The posed point is made only when kept (most points fall in a voxel already taken).
  Insert(state, p.time_gps_sow, slot, [&] { return MakePoint(state, p, pose); });
}

bool LineCloudBuilder::Admit(LineState& state, const LidarPoint& p) {
  if (state.cloud.raw_point_count++ == 0 && !spare_buffers_.empty()) {
    // A finished line's voxel index and times, their pages already faulted in (fresh pages
    // had cost a fifth of the pass). Taken here, in arrival order, before any of the line's
    // voxels is located.
    state.voxels = std::move(spare_buffers_.back().voxels);
    state.times = std::move(spare_buffers_.back().times);
    spare_buffers_.pop_back();
  }
  const double r2 = p.point_in_lidar_m.cast<double>().squaredNorm();
  return r2 >= options_.min_range_m * options_.min_range_m &&
         r2 <= options_.max_range_m * options_.max_range_m && std::isfinite(r2);
}

PosedPoint LineCloudBuilder::MakePoint(const LineState& state, const LidarPoint& p,
                                       const PoseWithQuaternion& pose) const {
  PosedPoint q;
  q.local_from_body_rotation.SetFromUnitQuaternion(pose.rotation_quaternion);
  q.local_from_body_translation_m = pose.pose.translation;
  q.point_in_lidar_m = p.point_in_lidar_m;
  q.time_since_line_start_s =
      static_cast<float>(p.time_gps_sow - state.cloud.line.begin_time_gps_sow);
  q.intensity = p.intensity;
  q.laser_id = p.laser_id;
  return q;
}

std::uint64_t LineCloudBuilder::VoxelOf(const LidarPoint& p, const Rigid3d& pose) const {
  if (!(options_.voxel_size_m > 0)) return 0;
  const Eigen::Vector3d x = pose * (initial_body_from_lidar_ * p.point_in_lidar_m.cast<double>());
  return VoxelKey(x, 1.0 / options_.voxel_size_m);
}

template <typename MakePointFn>
void LineCloudBuilder::Insert(LineState& state, double t, std::size_t slot,
                              const MakePointFn& make_point) {
  if (state.in_order && t < state.last_time) {
    // From now on ranks and times decide (see the class comment); the points so far came in
    // order, so their ranks are their indices (all below any later arrival).
    state.in_order = false;
    state.order.resize(state.kept());
    for (std::size_t i = 0; i < state.order.size(); ++i) state.order[i] = i;
  }
  state.last_time = std::max(state.last_time, t);
  const std::uint64_t rank = state.arrivals++;
  if (options_.voxel_size_m > 0) {
    const auto [index, inserted] =
        state.voxels.InsertAt(slot, static_cast<std::uint32_t>(state.kept()));
    if (!inserted) {
      // In order, the voxel's point is never later than this one.
      if (state.in_order || !(t < state.times[*index])) return;
      state.points[*index] = make_point();
      state.times[*index] = t;
      state.order[*index] = rank;
      return;
    }
  }
  state.Append(make_point(), t, state.points.empty() ? FirstCapacity(state.cloud.line) : 0,
               populator_.get());
  if (!state.in_order) state.order.push_back(rank);
}

std::size_t LineCloudBuilder::kept_points() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    n += states_[i] != nullptr ? states_[i]->kept() : finished_[i].points.size();
  }
  return n;
}

std::size_t LineCloudBuilder::BytesUsed() const {
  std::size_t bytes = 0;
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    bytes += states_[i] != nullptr ? states_[i]->Bytes() : LineCloudBytes(finished_[i]);
  }
  for (const SpareBuffers& spare : spare_buffers_) {
    bytes += spare.voxels.Bytes() + spare.times.capacity() * sizeof(double);
  }
  return bytes;
}

std::size_t LineCloudBuilder::FirstCapacity(const FlightLine& line) const {
  const double span = line.end_time_gps_sow - line.begin_time_gps_sow;
  const double expected = 1.1 * kept_per_s_ * std::max(span, 0.0);
  // At most 8 times the budget (or 8 Mi points without one): an address range the kernel
  // grants whatever the line's span.
  const double at_most =
      8.0 * static_cast<double>(std::max<std::size_t>(options_.max_points, 1 << 20));
  return std::max(options_.max_points, static_cast<std::size_t>(std::min(expected, at_most)));
}

LineCloud LineCloudBuilder::FinishLine(LineState& state) {
  const std::size_t n = state.kept();
  const double span = state.cloud.line.end_time_gps_sow - state.cloud.line.begin_time_gps_sow;
  if (span > 0.0) kept_per_s_ = std::max(kept_per_s_, static_cast<double>(n) / span);
  // Even thinning in time order to options.max_points keeps the coverage.
  const bool thin = options_.max_points > 0 && n > options_.max_points;
  const std::size_t m = thin ? options_.max_points : n;
  const double step = thin ? static_cast<double>(n) / options_.max_points : 1.0;
  LineCloud cloud = std::move(state.cloud);
  if (populator_ != nullptr) populator_->Wait();  // nothing is faulted in behind our back
  if (state.in_order) {
    // Arrival order is time order: the kept points are the cloud's, thinned in place (the
    // k-th kept comes from at or after k).
    cloud.points = std::move(state.points);
    if (thin) {
      for (std::size_t k = 0; k < m; ++k) {
        cloud.points[k] = cloud.points[static_cast<std::size_t>(k * step)];
      }
      cloud.points.resize(m);
    }
    // The unused tail's pages (thinned out, or faulted in ahead) go back without a copy.
    ReleasePages(cloud.points.data() + m, (cloud.points.capacity() - m) * sizeof(PosedPoint));
  } else {
    // Sorted by (time, arrival rank).
    std::vector<std::uint32_t> by_time(n);
    for (std::size_t i = 0; i < n; ++i) by_time[i] = static_cast<std::uint32_t>(i);
    std::sort(by_time.begin(), by_time.end(), [&](std::uint32_t a, std::uint32_t b) {
      const double ta = state.times[a], tb = state.times[b];
      return ta < tb || (ta == tb && state.order[a] < state.order[b]);
    });
    std::vector<std::uint64_t>().swap(state.order);
    cloud.points.reserve(m);
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t sorted = thin ? static_cast<std::size_t>(k * step) : k;
      cloud.points.push_back(state.points[by_time[sorted]]);
    }
  }
  std::vector<PosedPoint>().swap(state.points);
  state.voxels.Reset();
  state.times.clear();
  spare_buffers_.push_back({std::move(state.voxels), std::move(state.times)});
  cloud.line.point_count = cloud.raw_point_count;
  return cloud;
}

std::vector<LineCloud> LineCloudBuilder::Finish() {
  InsertPending();
  std::vector<LineCloud> clouds;
  clouds.reserve(lines_.size());
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    if (states_[i] != nullptr) {
      clouds.push_back(FinishLine(*states_[i]));
      states_[i].reset();
    } else {
      clouds.push_back(std::move(finished_[i]));
    }
  }
  lines_.clear();
  states_.clear();
  spare_buffers_.clear();
  finished_.clear();
  begin_times_.clear();
  last_line_ = 0;
  return clouds;
}

void RePoseLineCloud(LineCloud* cloud, double correction_s) {
  if (cloud->trajectory == nullptr || correction_s == cloud->time_offset_correction_s) return;
  Require(std::isfinite(correction_s), "time offset correction must be finite");
  Trajectory::Cursor cursor(*cloud->trajectory);
  for (PosedPoint& p : cloud->points) p = RePosedPoint(*cloud, p, correction_s, &cursor);
  cloud->time_offset_correction_s = correction_s;
}

PosedPoint RePosedPoint(const LineCloud& cloud, const PosedPoint& point, double correction_s,
                        Trajectory::Cursor* cursor) {
  const Trajectory& trajectory = *cloud.trajectory;
  const double begin = cloud.line.begin_time_gps_sow + correction_s;
  const double t = std::clamp(begin + point.time_since_line_start_s, trajectory.start_time(),
                              trajectory.end_time());
  const QuaternionPose pose = cursor->LocalQuaternionPoseAt(t);
  PosedPoint p = point;
  p.local_from_body_rotation.SetFromUnitQuaternion(pose.rotation);
  p.local_from_body_translation_m = pose.translation_m;
  return p;
}

std::size_t LineCloudBytes(const LineCloud& cloud) {
  return cloud.points.size() * sizeof(PosedPoint);
}

void LineCloudOptions::Check() const {
  Require(voxel_size_m >= 0 && std::isfinite(voxel_size_m), "line_cloud.voxel_size_m must be >= 0");
  Require(min_range_m >= 0, "line_cloud.min_range_m must be >= 0");
  Require(max_range_m > min_range_m, "line_cloud.max_range_m must be > min_range_m");
  Require(threads >= 0 && threads <= kMaxPosingThreads,
          "line_cloud.threads must be 0 (one per core) .. " + std::to_string(kMaxPosingThreads));
}

LineCloud BuildLineCloud(const FlightLine& line, const LidarPoint* begin, const LidarPoint* end,
                         const PoseAtTime& local_from_body_at,
                         const Rigid3d& initial_body_from_lidar, const LineCloudOptions& options,
                         ProgressSink* progress) {
  LineCloudBuilder builder({line}, local_from_body_at, initial_body_from_lidar, options);
  const std::size_t total = static_cast<std::size_t>(end - begin);
  constexpr std::size_t kChunk = 0x40000;  // points between progress and cancellation polls
  for (std::size_t done = 0; done < total; done += kChunk) {
    if (progress != nullptr) {
      if (progress->IsCancelRequested()) throw Cancelled{};
      progress->Update("line " + std::to_string(line.id) + ": posing points",
                       static_cast<double>(done) / total);
    }
    builder.Add(begin + done, begin + std::min(total, done + kChunk));
  }
  LineCloud cloud = std::move(builder.Finish().front());
  cloud.raw_point_count = total;
  cloud.line.point_count = total;
  return cloud;
}

void GeoreferenceLine(const LineCloud& cloud, const Rigid3d& body_from_lidar,
                      std::vector<Eigen::Vector3d>* points_in_local_m) {
  points_in_local_m->resize(cloud.points.size());
  const Eigen::Matrix3d r = body_from_lidar.rotation;
  const Eigen::Vector3d t = body_from_lidar.translation;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const PosedPoint& p = cloud.points[i];
    (*points_in_local_m)[i] = p.local_from_body_rotation.toRotationMatrix() *
                                  (r * p.point_in_lidar_m.cast<double>() + t) +
                              p.local_from_body_translation_m.vector();
  }
}

std::size_t DisplayPointCount(const LineCloud& cloud, std::size_t stride) {
  if (stride == 0) stride = 1;
  return (cloud.points.size() + stride - 1) / stride;
}

void GeoreferenceLineForDisplay(const LineCloud& cloud, const Rigid3d& body_from_lidar,
                                const Eigen::Vector3d& origin_in_local_m, std::size_t stride,
                                Eigen::Vector3f* out) {
  if (stride == 0) stride = 1;
  const Eigen::Matrix3d r = body_from_lidar.rotation;
  const Eigen::Vector3d t = body_from_lidar.translation;
  for (std::size_t i = 0; i < cloud.points.size(); i += stride) {
    const PosedPoint& p = cloud.points[i];
    const Eigen::Vector3d x = p.local_from_body_rotation.toRotationMatrix() *
                                  (r * p.point_in_lidar_m.cast<double>() + t) +
                              p.local_from_body_translation_m.vector() - origin_in_local_m;
    *out++ = x.cast<float>();
  }
}

void GeoreferenceLineForDisplay(const LineCloud& cloud, const Rigid3d& body_from_lidar,
                                const Eigen::Vector3d& origin_in_local_m, std::size_t stride,
                                std::vector<Eigen::Vector3f>* points_m) {
  points_m->resize(DisplayPointCount(cloud, stride));
  GeoreferenceLineForDisplay(cloud, body_from_lidar, origin_in_local_m, stride, points_m->data());
}

}  // namespace boresight

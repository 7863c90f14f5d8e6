#pragma once
// Helpers shared by the pipeline's source files (not part of its interface).

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/pipeline/pipeline.h"

namespace boresight::detail {

// The cloud of flight line `line_id`; throws Error when there is none.
const LineCloud& CloudOfLine(const std::vector<LineCloud>& clouds, int line_id);
// The planes by (line id, plane index).
std::map<PlaneRef, const DetectedPlane*> PlaneIndex(const std::vector<DetectedPlane>& planes);

// One point of `cloud` for the solver, with the body's motion at its time when the cloud has
// a trajectory.
SolverPoint ToSolverPoint(const LineCloud& cloud, const PosedPoint& p, int group, int line);
// Per group, the box of its points georeferenced with `extrinsics`, grown by
// kTurnPointBoxMarginM.
std::vector<Eigen::AlignedBox3d> GroupBoxes(const std::vector<SolverPoint>& points,
                                            std::size_t group_count, const Extrinsics& extrinsics);
// Per group, the indices of `cloud`'s points inside its box and within `max_distance_m` of
// its plane (the nearest such plane when several), georeferenced with `extrinsics`.
std::vector<std::vector<std::uint32_t>> PointsOnGroups(
    const LineCloud& cloud, const std::vector<Eigen::AlignedBox3d>& boxes,
    const std::vector<Eigen::Vector4d>& planes, const Extrinsics& extrinsics,
    double max_distance_m);

// The threads ForEachInParallel runs for `requested_threads` (0: one per core, at most 4).
inline std::size_t ParallelThreads(int requested_threads) {
  return requested_threads > 0
             ? static_cast<std::size_t>(requested_threads)
             : std::max<std::size_t>(1,
                                     std::min<std::size_t>(std::thread::hardware_concurrency(), 4));
}

// task(i, thread) for i in [0, count) on ParallelThreads(requested_threads) threads, each index
// once; `thread` (0 .. threads - 1) lets a task reuse per-thread scratch. The first exception
// is rethrown after all threads stopped (the others then take no new index). Results are the
// caller's: store them by index for a deterministic order.
template <typename Task>
void ForEachInParallel(std::size_t count, int requested_threads, const Task& task) {
  const std::size_t threads = ParallelThreads(requested_threads);
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto work = [&](std::size_t thread) {
    for (std::size_t i = next++; i < count; i = next++) {
      try {
        task(i, thread);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = count;
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < std::min(threads, count); ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// A number as GetPipelineOption writes it ("0.070000000000000007") in the shortest text that
// reads back as the same double ("0.07"); integers and other text as they are.
std::string ShortestNumberText(const std::string& text);

}  // namespace boresight::detail

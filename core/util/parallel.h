#pragma once
// Running independent tasks on a few threads, results by index (deterministic whatever the
// thread count). Used by plane detection, the information floor, the split test and the
// line clouds' posing.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace boresight {

// The threads ForEachInParallel runs for `requested_threads` (0: one per core, at most
// `at_most`).
inline std::size_t ParallelThreads(int requested_threads, int at_most = 4) {
  return requested_threads > 0 ? static_cast<std::size_t>(requested_threads)
                               : std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1,
                                                         static_cast<std::size_t>(at_most));
}

// task(i, thread) for i in [0, count) on ParallelThreads(requested_threads) threads, each index
// once; `thread` (0 .. threads - 1) lets a task reuse per-thread scratch. The first exception
// is rethrown after all threads stopped (the others then take no new index). Results are the
// caller's: store them by index for a deterministic order.
template <typename Task>
void ForEachInParallel(std::size_t count, int requested_threads, const Task& task,
                       int at_most = 4) {
  const std::size_t threads = ParallelThreads(requested_threads, at_most);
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

}  // namespace boresight

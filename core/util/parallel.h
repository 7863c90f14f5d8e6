#pragma once
// Running independent tasks on a few threads, results by index (deterministic whatever the
// thread count). Used by plane detection, the information floor, the split test and the
// line clouds' posing (ThreadPool: the same on threads that outlive one call).

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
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

// Threads that live as long as the pool, for many small calls (a thread started per call
// often starts only after the caller has done all the work). The caller is thread 0; ForEach
// returns when every index is done. One ForEach at a time (not re-entrant).
class ThreadPool {
 public:
  // ParallelThreads(requested_threads, at_most) threads in all, the caller's included.
  explicit ThreadPool(int requested_threads, int at_most = 4)
      : size_(ParallelThreads(requested_threads, at_most)) {
    for (std::size_t t = 1; t < size_; ++t) helpers_.emplace_back([this, t] { HelperLoop(t); });
  }
  ~ThreadPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : helpers_) t.join();
  }
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  std::size_t size() const { return size_; }

  // task(i, thread) for i in [0, count), each index once; `thread` (0 .. size() - 1) lets a
  // task reuse per-thread scratch. The first exception is rethrown after all threads stopped
  // (the others then take no new index). Results are the caller's: store them by index for a
  // deterministic order.
  template <typename Task>
  void ForEach(std::size_t count, const Task& task) {
    if (count == 0) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      task_ = [&task](std::size_t i, std::size_t thread) { task(i, thread); };
      count_ = count;
      next_ = 0;
      error_ = nullptr;
      busy_ = helpers_.size();
      ++generation_;
    }
    wake_.notify_all();
    Work(0);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return busy_ == 0; });
    task_ = nullptr;
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void Work(std::size_t thread) {
    for (std::size_t i = next_++; i < count_; i = next_++) {
      try {
        task_(i, thread);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex_);
        if (!error_) error_ = std::current_exception();
        next_ = count_;
      }
    }
  }
  void HelperLoop(std::size_t thread) {
    std::size_t seen = 0;
    while (true) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      Work(thread);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --busy_;
      }
      done_.notify_one();
    }
  }

  const std::size_t size_;
  std::vector<std::thread> helpers_;
  std::mutex mutex_;        // guards the call's set-up, busy_, generation_ and stop_
  std::mutex error_mutex_;  // guards error_ while the tasks run
  std::condition_variable wake_, done_;
  std::function<void(std::size_t, std::size_t)> task_;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  std::exception_ptr error_;
  std::size_t busy_ = 0;        // helpers still working on the current call
  std::size_t generation_ = 0;  // calls so far
  bool stop_ = false;
};

// ThreadPool::ForEach on ParallelThreads(requested_threads, at_most) threads (no more than
// `count`), started for this call.
template <typename Task>
void ForEachInParallel(std::size_t count, int requested_threads, const Task& task,
                       int at_most = 4) {
  if (count == 0) return;
  const int threads =
      static_cast<int>(std::min(ParallelThreads(requested_threads, at_most), count));
  ThreadPool pool(threads, threads);
  pool.ForEach(count, task);
}

}  // namespace boresight

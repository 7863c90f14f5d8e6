// StreamFlightPointsOnWorker: the reader decodes on the calling thread while one worker runs
// the sink, with at most kCapacity batches in between.
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

#include "core/flight/flight.h"

namespace boresight {
namespace {

// Batches from the reader thread to the worker thread, at most kCapacity waiting.
class BatchQueue {
 public:
  static constexpr std::size_t kCapacity = 4;
  // False when the consumer gave up (Abort).
  bool Push(const LidarPoints& batch) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return aborted_ || batches_.size() < kCapacity; });
    if (aborted_) return false;
    batches_.push_back(batch);
    changed_.notify_all();
    return true;
  }
  // False at the end (Close) or on Abort.
  bool Pop(LidarPoints* batch) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return aborted_ || closed_ || !batches_.empty(); });
    if (aborted_ || batches_.empty()) return false;
    batch->swap(batches_.front());
    batches_.pop_front();
    changed_.notify_all();
    return true;
  }
  void Close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    changed_.notify_all();
  }
  void Abort() {
    std::lock_guard<std::mutex> lock(mutex_);
    aborted_ = true;
    changed_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<LidarPoints> batches_;
  bool closed_ = false;
  bool aborted_ = false;
};

}  // namespace

FlightLoadStats StreamFlightPointsOnWorker(const FlightManifest& manifest,
                                           const Trajectory& trajectory,
                                           const LoadFlightOptions& options,
                                           const FlightPointSink& sink, ProgressSink* progress) {
  BatchQueue queue;
  std::exception_ptr worker_error;
  std::thread worker([&] {
    try {
      LidarPoints batch;
      while (queue.Pop(&batch)) sink(batch);
    } catch (...) {
      worker_error = std::current_exception();
      queue.Abort();
    }
  });
  struct WorkerFailed {};
  FlightLoadStats stats;
  try {
    stats = StreamFlightPoints(
        manifest, trajectory, options,
        [&](const LidarPoints& points) {
          if (!queue.Push(points)) throw WorkerFailed{};
        },
        progress);
  } catch (...) {
    queue.Abort();
    worker.join();
    if (worker_error) std::rethrow_exception(worker_error);
    throw;  // Cancelled or the reader's Error
  }
  queue.Close();
  worker.join();
  if (worker_error) std::rethrow_exception(worker_error);
  return stats;
}

}  // namespace boresight

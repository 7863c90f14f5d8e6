#pragma once
// A tiny Qt-free progress/cancel interface: long-running core work reports through it and
// polls it for cancellation. The CLI prints; the desktop app forwards to queued signals.
// Implementations must be thread-safe: core code may call them from worker threads.

#include <atomic>
#include <string>

namespace boresight {

class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  // stage: short human name ("reading lidar.pcap"); fraction in [0, 1] or < 0 if unknown.
  virtual void Update(const std::string& stage, double fraction) = 0;
  // Polled by long loops (at least every ~100 ms of work); true ends the work early.
  virtual bool IsCancelRequested() const { return false; }
};

// A sink that ignores progress and cancels when Cancel() was called (from any thread).
class CancelFlag : public ProgressSink {
 public:
  void Update(const std::string&, double) override {}
  bool IsCancelRequested() const override { return cancel_.load(); }
  void Cancel() { cancel_.store(true); }

 private:
  std::atomic<bool> cancel_{false};
};

// Thrown by core work that stopped because the sink asked it to.
struct Cancelled {};

}  // namespace boresight

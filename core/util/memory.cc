#include "core/util/memory.h"

#include <cerrno>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace boresight {
namespace {

#if defined(__linux__)
// madvise(advice) on the whole `page`-sized pages inside [data, data + bytes), if any. A
// failure (e.g. no transparent huge pages in this kernel) leaves the memory as it was: these
// are hints, with nothing to report.
void AdviseWholePages(void* data, std::size_t bytes, std::uintptr_t page, int advice) {
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + page - 1) & ~(page - 1);
  const std::uintptr_t last = (begin + bytes) & ~(page - 1);
  if (data == nullptr || last <= first) return;
  (void)madvise(reinterpret_cast<void*>(first), last - first, advice);
}
#endif

}  // namespace

void AdviseHugePages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  AdviseWholePages(data, bytes, std::uintptr_t{2} << 20, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

void ReleasePages(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_DONTNEED)
  AdviseWholePages(data, bytes, static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE)), MADV_DONTNEED);
#else
  (void)data;
  (void)bytes;
#endif
}

PagePopulator::~PagePopulator() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    ranges_.clear();
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void PagePopulator::Populate(void* data, std::size_t bytes) {
#if defined(__linux__)
  if (data == nullptr || bytes == 0) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (unsupported_) return;
  ranges_.emplace_back(static_cast<char*>(data), bytes);
  if (!thread_.joinable()) thread_ = std::thread([this] { Run(); });
  changed_.notify_all();
#else
  (void)data;
  (void)bytes;
#endif
}

void PagePopulator::Wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return ranges_.empty() && !busy_; });
}

void PagePopulator::Run() {
#if defined(__linux__)
  constexpr int kPopulateWrite = 23;  // MADV_POPULATE_WRITE (Linux 5.14)
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    changed_.wait(lock, [&] { return stop_ || !ranges_.empty(); });
    if (stop_) return;
    const auto [data, bytes] = ranges_.front();
    ranges_.pop_front();
    busy_ = true;
    lock.unlock();
    const auto begin = reinterpret_cast<std::uintptr_t>(data) & ~(page - 1);
    const auto end = reinterpret_cast<std::uintptr_t>(data) + bytes;
    const bool refused =
        madvise(reinterpret_cast<void*>(begin), end - begin, kPopulateWrite) != 0 &&
        errno == EINVAL;
    lock.lock();
    busy_ = false;
    if (refused) {
      unsupported_ = true;
      ranges_.clear();
    }
    changed_.notify_all();
  }
#endif
}

}  // namespace boresight

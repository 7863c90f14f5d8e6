#include "core/util/memory.h"

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <utility>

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

namespace {
constexpr std::uintptr_t kHugePageBytes = std::uintptr_t{2} << 20;
}  // namespace

PageBlock::PageBlock(std::size_t bytes, bool huge_pages) : bytes_(bytes) {
  if (bytes == 0) return;
#if defined(__linux__)
  // Mapped with one huge page to spare, then trimmed to the aligned part.
  const std::size_t mapped = bytes + kHugePageBytes;
  void* region = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (region == MAP_FAILED) throw std::bad_alloc();
  const auto begin = reinterpret_cast<std::uintptr_t>(region);
  const std::uintptr_t aligned = (begin + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t end = (aligned + bytes + page - 1) & ~(page - 1);
  if (aligned > begin) munmap(region, aligned - begin);
  if (begin + mapped > end) munmap(reinterpret_cast<void*>(end), begin + mapped - end);
  data_ = reinterpret_cast<void*>(aligned);
#else
  data_ = std::aligned_alloc(kHugePageBytes, (bytes + kHugePageBytes - 1) & ~(kHugePageBytes - 1));
  if (data_ == nullptr) throw std::bad_alloc();
  std::memset(data_, 0, bytes);
#endif
  if (huge_pages) AdviseHugePages(data_, bytes);
}

PageBlock::~PageBlock() { Release(); }

void PageBlock::Release() {
  if (data_ == nullptr) return;
#if defined(__linux__)
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  munmap(data_, (bytes_ + page - 1) & ~(page - 1));
#else
  std::free(data_);
#endif
  data_ = nullptr;
  bytes_ = 0;
}

PageBlock& PageBlock::operator=(PageBlock&& other) noexcept {
  if (this != &other) {
    Release();
    data_ = std::exchange(other.data_, nullptr);
    bytes_ = std::exchange(other.bytes_, 0);
  }
  return *this;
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

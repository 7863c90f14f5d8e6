#pragma once
// Hints about large buffers that are filled once, front to back.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <thread>
#include <utility>

namespace boresight {

// Asks the kernel to back the whole 2 MiB pages inside [data, data + bytes) with huge pages
// when they are first written (Linux transparent huge pages in "madvise" mode; elsewhere, or
// for small buffers, nothing). A fresh 4 KiB page costs a fault on first write; a line cloud
// writes hundreds of megabytes. Only a hint: the contents and the result never change.
void AdviseHugePages(void* data, std::size_t bytes);

// Gives the whole pages inside [data, data + bytes) back to the kernel (they read as zeros
// afterwards): for the unused tail of a buffer that stays allocated. Elsewhere than on Linux,
// nothing.
void ReleasePages(void* data, std::size_t bytes);

// `bytes` of zeroed memory straight from the kernel, aligned to 2 MiB, given back to the kernel
// when destroyed (memory from the C heap can stay with the process after it is freed; a line
// cloud's voxel index takes and frees hundreds of MiB). With `huge_pages`, AdviseHugePages on
// it. Throws std::bad_alloc when the kernel has no memory to give. Move-only.
class PageBlock {
 public:
  PageBlock() = default;
  PageBlock(std::size_t bytes, bool huge_pages);
  ~PageBlock();
  PageBlock(PageBlock&& other) noexcept { *this = std::move(other); }
  PageBlock& operator=(PageBlock&& other) noexcept;
  PageBlock(const PageBlock&) = delete;
  PageBlock& operator=(const PageBlock&) = delete;

  void* data() const { return data_; }
  std::size_t bytes() const { return bytes_; }

 private:
  void Release();
  void* data_ = nullptr;
  std::size_t bytes_ = 0;
};

// Faults in the pages of ranges a writer will soon write, on a thread of its own (Linux
// madvise MADV_POPULATE_WRITE, kernel 5.14+; elsewhere, or where the kernel refuses it,
// nothing happens): the kernel zeroes fresh pages on another core instead of in the writer's
// page faults. Contents never change. Populate() queues a range and returns at once; Wait()
// returns once every queued range is done: call it before the memory is freed or released.
class PagePopulator {
 public:
  PagePopulator() = default;
  ~PagePopulator();
  PagePopulator(const PagePopulator&) = delete;
  PagePopulator& operator=(const PagePopulator&) = delete;

  void Populate(void* data, std::size_t bytes);
  void Wait();

 private:
  void Run();

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<char*, std::size_t>> ranges_;
  bool busy_ = false;
  bool stop_ = false;
  bool unsupported_ = false;  // the kernel refused: later ranges are dropped
  std::thread thread_;        // started by the first range
};

}  // namespace boresight

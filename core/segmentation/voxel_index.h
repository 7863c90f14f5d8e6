#pragma once
// The voxel grid of a line cloud (LineCloudBuilder): a voxel's key, and the index from keys to
// the voxel's kept point.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/util/memory.h"

namespace boresight {

// The voxel of a point (local frame, m) for voxels of 1/inv_size m: 21 bits per axis
// (+-1048576 voxels; at 0.05 m that is +-52 km around the origin).
inline std::uint64_t VoxelKey(const Eigen::Vector3d& x, double inv_size) {
  auto axis = [&](double v) {
    // Clamped before the conversion (a NaN goes to the lowest voxel).
    const double k = std::floor(v * inv_size) + (1 << 20);
    return static_cast<std::uint64_t>(k >= 0.0 ? std::min(k, double{(1 << 21) - 1}) : 0.0);
  };
  return axis(x.x()) | (axis(x.y()) << 21) | (axis(x.z()) << 42);
}

// Voxel key -> index of the voxel's point, in two levels: the voxels' 4x4x4 bricks, each
// with a block of 64 values (one per voxel, kNone while empty), and a hash table of the bricks
// (open addressing, linear probing, load <= 0.5). A scan's next return mostly falls in the
// brick of the same laser's last one, and the last bricks found are kept in a small cache, so
// most inserts touch memory already in cache (a hash of the whole key put every return in a
// random cache line, and those misses had been most of the thinning's cost). A brick holds
// 7-17 kept voxels on the simulated flights: 17-46 bytes per voxel with the table.
class VoxelIndex {
 public:
  static constexpr std::uint32_t kNone = ~std::uint32_t{0};  // an empty voxel of a block

  VoxelIndex() = default;
  // Move-only; an index moved from is empty and can be used again (its cache of bricks, too).
  VoxelIndex(VoxelIndex&& other) noexcept { *this = std::move(other); }
  VoxelIndex& operator=(VoxelIndex&& other) noexcept {
    if (this == &other) return *this;
    table_ = std::move(other.table_);
    chunks_ = std::move(other.chunks_);
    cache_ = other.cache_;
    other.table_.clear();
    other.chunks_.clear();
    other.cache_.fill(BrickEntry());
    bricks_ = std::exchange(other.bricks_, 0);
    bricks_written_ = std::exchange(other.bricks_written_, 0);
    mask_ = std::exchange(other.mask_, 0);
    return *this;
  }

  // The value stored for `key`, or stores `value` there; second = true when it was stored.
  // The pointer is valid until the next Insert.
  std::pair<std::uint32_t*, bool> Insert(std::uint64_t key, std::uint32_t value) {
    return InsertAt(Locate(key), value);
  }
  // Insert in two steps, for a caller that finds a key's place a few points ahead of storing
  // there: Locate makes the key's brick block (all empty) if it has none and returns the key's
  // slot, which stays valid until Reset; PrefetchSlot starts loading it into the cache (the
  // blocks are far larger than the cache); InsertAt is Insert at that slot.
  std::size_t Locate(std::uint64_t key) {
    return BlockOf(BrickOf(key)) * kBrickVoxels + InBrick(key);
  }
  void PrefetchSlot(std::size_t slot) const { __builtin_prefetch(&Value(slot), 1); }
  std::pair<std::uint32_t*, bool> InsertAt(std::size_t slot, std::uint32_t value) {
    std::uint32_t& v = Value(slot);
    if (v != kNone) return {&v, false};
    v = value;
    return {&v, true};
  }
  // Starts loading the table slot of `key`'s brick into the cache (for a key located a few
  // points later).
  void Prefetch(std::uint64_t key) const {
    if (table_.empty()) return;
    __builtin_prefetch(&table_[Slot(BrickOf(key))]);
  }
  std::size_t Bytes() const {
    return table_.capacity() * sizeof(BrickEntry) +
           bricks_written_ * kBrickVoxels * sizeof(std::uint32_t);
  }
  // Empty, keeping the memory (pages already faulted in) for the next line.
  void Reset() {
    std::fill(table_.begin(), table_.end(), BrickEntry());
    cache_.fill(BrickEntry());
    bricks_ = 0;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // no brick id is all ones
  static constexpr std::size_t kBrickVoxels = 64;
  static constexpr std::size_t kCacheSize = 64;  // recent bricks (a VLP-32 has 32 lasers)
  // The blocks are stored in chunks of 2 MiB (from the second on a huge page each, where the
  // kernel gives them): a new chunk when the last is full, so that growing never copies a block
  // (the doubling of one buffer had been a fifth of a line cloud's first pass, half of it the
  // copy's fresh pages).
  static constexpr int kChunkBits = 19;
  static constexpr std::size_t kChunkValues = std::size_t{1} << kChunkBits;

  static std::uint64_t BrickOf(std::uint64_t key) {
    constexpr std::uint64_t kAxis = (1u << 21) - 1;  // VoxelKey: 21 bits per axis
    return ((key & kAxis) >> 2) | ((((key >> 21) & kAxis) >> 2) << 19) | ((key >> 44) << 38);
  }
  static std::size_t InBrick(std::uint64_t key) {
    return static_cast<std::size_t>((key & 3) | (((key >> 21) & 3) << 2) |
                                    (((key >> 42) & 3) << 4));
  }
  static std::size_t Hash(std::uint64_t brick) {
    return static_cast<std::size_t>((brick * 0x9E3779B97F4A7C15ull) >> 20);
  }
  std::size_t Slot(std::uint64_t brick) const { return Hash(brick) & mask_; }
  std::uint32_t& Value(std::size_t slot) const {
    return static_cast<std::uint32_t*>(
        chunks_[slot >> kChunkBits].data())[slot & (kChunkValues - 1)];
  }

  // The block of `brick`, made (all empty) if it has none yet.
  std::size_t BlockOf(std::uint64_t brick) {
    BrickEntry& cached = cache_[Hash(brick) % kCacheSize];
    if (cached.brick == brick) return cached.block;
    if (2 * (bricks_ + 1) > table_.size()) Grow();
    std::size_t slot = Slot(brick);
    while (table_[slot].brick != kEmpty && table_[slot].brick != brick) slot = (slot + 1) & mask_;
    BrickEntry& entry = table_[slot];
    if (entry.brick == kEmpty) {
      const std::size_t block = bricks_++;
      entry = {brick, static_cast<std::uint32_t>(block)};
      if ((block * kBrickVoxels >> kChunkBits) == chunks_.size()) {
        // The first in small pages: a small line faults in only the few it writes.
        chunks_.emplace_back(kChunkValues * sizeof(std::uint32_t), !chunks_.empty());
      }
      std::fill_n(&Value(block * kBrickVoxels), kBrickVoxels, kNone);
      bricks_written_ = std::max(bricks_written_, bricks_);
    }
    cached = entry;
    return cached.block;
  }
  void Grow() {
    const std::size_t capacity = table_.empty() ? 1024 : 2 * table_.size();
    std::vector<BrickEntry> old(capacity);
    old.swap(table_);
    mask_ = capacity - 1;
    for (const BrickEntry& e : old) {
      if (e.brick == kEmpty) continue;
      std::size_t slot = Slot(e.brick);
      while (table_[slot].brick != kEmpty) slot = (slot + 1) & mask_;
      table_[slot] = e;
    }
  }

  // A brick and its block's number: a slot of the hash table (one cache line holds both, so a
  // lookup misses the cache once) and of the cache of recent bricks.
  struct BrickEntry {
    std::uint64_t brick = kEmpty;
    std::uint32_t block = 0;
  };
  std::vector<BrickEntry> table_;  // open addressing; brick kEmpty: a free slot
  std::vector<PageBlock> chunks_;
  std::array<BrickEntry, kCacheSize> cache_;
  std::size_t bricks_ = 0;  // blocks in use
  // The most blocks in use so far (their pages written; the chunks beyond hold nothing).
  std::size_t bricks_written_ = 0;
  std::size_t mask_ = 0;
};

}  // namespace boresight

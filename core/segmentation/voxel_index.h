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
// 7-17 kept voxels on the simulated flights: 17-40 bytes per voxel with the table.
class VoxelIndex {
 public:
  static constexpr std::uint32_t kNone = ~std::uint32_t{0};  // an empty voxel of a block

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
  void PrefetchSlot(std::size_t slot) const { __builtin_prefetch(&blocks_[slot], 1); }
  std::pair<std::uint32_t*, bool> InsertAt(std::size_t slot, std::uint32_t value) {
    std::uint32_t& v = blocks_[slot];
    if (v != kNone) return {&v, false};
    v = value;
    return {&v, true};
  }
  // Starts loading the table slot of `key`'s brick into the cache (for a key located a few
  // points later).
  void Prefetch(std::uint64_t key) const {
    if (brick_keys_.empty()) return;
    __builtin_prefetch(&brick_keys_[Slot(BrickOf(key))]);
  }
  std::size_t Bytes() const {
    return brick_keys_.capacity() * sizeof(std::uint64_t) +
           brick_blocks_.capacity() * sizeof(std::uint32_t) +
           blocks_written_ * sizeof(std::uint32_t);
  }
  // Empty, keeping the memory (pages already faulted in) for the next line.
  void Reset() {
    std::fill(brick_keys_.begin(), brick_keys_.end(), kEmpty);
    blocks_.clear();
    cache_.fill(CacheEntry());
    bricks_ = 0;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // no brick id is all ones
  static constexpr std::size_t kBrickVoxels = 64;
  static constexpr std::size_t kCacheSize = 64;  // recent bricks (a VLP-32 has 32 lasers)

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

  // The block of `brick`, made (all empty) if it has none yet.
  std::size_t BlockOf(std::uint64_t brick) {
    CacheEntry& cached = cache_[Hash(brick) % kCacheSize];
    if (cached.brick == brick) return cached.block;
    if (2 * (bricks_ + 1) > brick_keys_.size()) Grow();
    std::size_t slot = Slot(brick);
    while (brick_keys_[slot] != kEmpty && brick_keys_[slot] != brick) slot = (slot + 1) & mask_;
    if (brick_keys_[slot] == kEmpty) {
      brick_keys_[slot] = brick;
      brick_blocks_[slot] = static_cast<std::uint32_t>(bricks_++);
      if (blocks_.size() == blocks_.capacity()) {
        // Doubling by hand, so that the new buffer can ask for huge pages.
        std::vector<std::uint32_t> more;
        more.reserve(std::max<std::size_t>(64 * kBrickVoxels, 2 * blocks_.size()));
        AdviseHugePages(more.data(), more.capacity() * sizeof(std::uint32_t));
        more.assign(blocks_.begin(), blocks_.end());
        blocks_.swap(more);
      }
      blocks_.resize(blocks_.size() + kBrickVoxels, kNone);
      blocks_written_ = std::max(blocks_written_, blocks_.size());
    }
    cached = {brick, brick_blocks_[slot]};
    return cached.block;
  }
  void Grow() {
    const std::size_t capacity = brick_keys_.empty() ? 1024 : 2 * brick_keys_.size();
    std::vector<std::uint64_t> old_keys(capacity, kEmpty);
    std::vector<std::uint32_t> old_blocks(capacity, 0);
    old_keys.swap(brick_keys_);
    old_blocks.swap(brick_blocks_);
    mask_ = capacity - 1;
    for (std::size_t i = 0; i < old_keys.size(); ++i) {
      if (old_keys[i] == kEmpty) continue;
      std::size_t slot = Slot(old_keys[i]);
      while (brick_keys_[slot] != kEmpty) slot = (slot + 1) & mask_;
      brick_keys_[slot] = old_keys[i];
      brick_blocks_[slot] = old_blocks[i];
    }
  }

  struct CacheEntry {
    std::uint64_t brick = kEmpty;
    std::uint32_t block = 0;
  };
  std::vector<std::uint64_t> brick_keys_;    // per table slot: the brick, or kEmpty
  std::vector<std::uint32_t> brick_blocks_;  // per table slot: its block's number
  std::vector<std::uint32_t> blocks_;        // kBrickVoxels values per block
  std::array<CacheEntry, kCacheSize> cache_;
  std::size_t bricks_ = 0;
  // The most values blocks_ has held (its pages written; the capacity beyond holds nothing).
  std::size_t blocks_written_ = 0;
  std::size_t mask_ = 0;
};

}  // namespace boresight

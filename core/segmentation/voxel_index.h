#pragma once
// The voxel grid of a line cloud (LineCloudBuilder): a voxel's key, and the index from keys to
// the voxel's kept point.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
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
// brick of the same laser's last one, and the bricks found lately are kept in a cache, so
// most inserts touch memory already in cache (a hash of the whole key put every return in a
// random cache line, and those misses had been most of the thinning's cost). On
// `survey-10min` one insert in 5.5 looks in the table. A brick holds 7-17 kept voxels on the
// simulated flights: 17-46 bytes per voxel with the table.
class VoxelIndex {
 public:
  static constexpr std::uint32_t kNone = ~std::uint32_t{0};  // an empty voxel of a block

  VoxelIndex() = default;
  // Move-only; an index moved from is empty and can be used again.
  VoxelIndex(VoxelIndex&& other) noexcept { *this = std::move(other); }
  VoxelIndex& operator=(VoxelIndex&& other) noexcept {
    if (this == &other) return *this;
    table_ = std::move(other.table_);
    chunks_ = std::move(other.chunks_);
    cache_ = std::move(other.cache_);
    other.chunks_.clear();
    other.cache_.clear();
    bricks_ = std::exchange(other.bricks_, 0);
    bricks_written_ = std::exchange(other.bricks_written_, 0);
    mask_ = std::exchange(other.mask_, 0);
    shift_ = std::exchange(other.shift_, 63);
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
    if (TableSize() == 0) return;
    __builtin_prefetch(&Table()[Slot(BrickOf(key))]);
  }
  std::size_t Bytes() const {
    return (TableSize() + cache_.size()) * sizeof(BrickEntry) +
           bricks_written_ * kBrickVoxels * sizeof(std::uint32_t);
  }
  // Empty, keeping the memory (pages already faulted in) for the next line.
  void Reset() {
    std::fill_n(Table(), TableSize(), BrickEntry());
    std::fill(cache_.begin(), cache_.end(), BrickEntry());
    bricks_ = 0;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // no brick id is all ones
  static constexpr std::size_t kBrickVoxels = 64;
  // Recent bricks, direct mapped (256 KiB): the bricks the lasers swept in the last rotations,
  // which the next lasers sweep again.
  static constexpr std::size_t kCacheSize = 16384;
  static constexpr int kCacheShift = 50;  // 64 - log2(kCacheSize)
  static_assert(kCacheSize == std::size_t{1} << (64 - kCacheShift));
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
  // The bricks' hash (SplitMix64's finalizer), whose top bits give the table's slot and the
  // cache's. Every bit of the brick moves every bit of the hash; the product by one constant
  // used before left z out of the slot, and a lookup had probed 12 slots on average on
  // `survey-10min` (1.75 now).
  static std::uint64_t Mix(std::uint64_t brick) {
    std::uint64_t x = brick;
    x ^= x >> 30;
    x *= 0xBF58476D1CE4E5B9ull;
    x ^= x >> 27;
    x *= 0x94D049BB133111EBull;
    return x ^ (x >> 31);
  }
  std::size_t Slot(std::uint64_t brick) const {
    return static_cast<std::size_t>(Mix(brick) >> shift_);
  }
  std::uint32_t& Value(std::size_t slot) const {
    return static_cast<std::uint32_t*>(
        chunks_[slot >> kChunkBits].data())[slot & (kChunkValues - 1)];
  }

  // The block of `brick`, made (all empty) if it has none yet.
  std::size_t BlockOf(std::uint64_t brick) {
    if (TableSize() == 0) Grow();  // the first brick: the table and the cache are made
    BrickEntry& cached = cache_[Mix(brick) >> kCacheShift];
    if (cached.brick == brick) return cached.block;
    if (2 * (bricks_ + 1) > TableSize()) Grow();
    BrickEntry* table = Table();
    std::size_t slot = Slot(brick);
    while (table[slot].brick != kEmpty && table[slot].brick != brick) slot = (slot + 1) & mask_;
    BrickEntry& entry = table[slot];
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
  // Twice the slots (1024 at first), the bricks placed again. A table of 2 MiB or more is on
  // huge pages where the kernel gives them: its lookups are random, and on small pages each
  // misses the TLB as well as the cache.
  void Grow() {
    const std::size_t capacity = TableSize() == 0 ? 1024 : 2 * TableSize();
    const std::size_t bytes = capacity * sizeof(BrickEntry);
    PageBlock grown(bytes, bytes >= (std::size_t{2} << 20));
    BrickEntry* table = static_cast<BrickEntry*>(grown.data());
    std::uninitialized_fill_n(table, capacity, BrickEntry());
    const BrickEntry* old = Table();
    const std::size_t old_size = TableSize();
    mask_ = capacity - 1;
    shift_ = 64 - __builtin_ctzll(capacity);
    for (std::size_t k = 0; k < old_size; ++k) {
      const BrickEntry& e = old[k];
      if (e.brick == kEmpty) continue;
      std::size_t slot = Slot(e.brick);
      while (table[slot].brick != kEmpty) slot = (slot + 1) & mask_;
      table[slot] = e;
    }
    table_ = std::move(grown);
    cache_.resize(kCacheSize);
  }

  // A brick and its block's number: a slot of the hash table (one cache line holds both, so a
  // lookup misses the cache once) and of the cache of recent bricks.
  struct BrickEntry {
    std::uint64_t brick = kEmpty;
    std::uint32_t block = 0;
  };
  BrickEntry* Table() const { return static_cast<BrickEntry*>(table_.data()); }
  // The table's slots (0 for an index moved from: PageBlock's move empties it).
  std::size_t TableSize() const { return table_.bytes() / sizeof(BrickEntry); }
  PageBlock table_;  // open addressing; brick kEmpty: a free slot
  std::vector<PageBlock> chunks_;
  std::vector<BrickEntry> cache_;  // kCacheSize, direct mapped; made with the table
  std::size_t bricks_ = 0;         // blocks in use
  // The most blocks in use so far (their pages written; the chunks beyond hold nothing).
  std::size_t bricks_written_ = 0;
  std::size_t mask_ = 0;
  int shift_ = 63;  // 64 - log2(table size)
};

}  // namespace boresight

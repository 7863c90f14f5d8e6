// SHA-256 (FIPS 180-4), used to record input-file checksums in calibration outputs.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <cpuid.h>
#include <immintrin.h>
#define BORESIGHT_SHA_NI 1
#endif

#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "core/util/progress.h"

namespace boresight {
namespace {

constexpr std::array<std::uint32_t, 64> kRoundConstants = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
    0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
    0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
    0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
    0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
    0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
    0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
    0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
    0xc67178f2};

inline std::uint32_t RotateRight(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

#ifdef BORESIGHT_SHA_NI
bool CpuHasShaInstructions() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  const bool ssse3 = (c & (1u << 9)) != 0, sse41 = (c & (1u << 19)) != 0;
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return false;
  return ssse3 && sse41 && (b & (1u << 29)) != 0;  // leaf 7 EBX bit 29: SHA
}

// The x86 SHA extensions: the state as (A, B, E, F) and (C, D, G, H), two rounds per
// instruction, the message schedule four words at a time.
__attribute__((target("sha,sse4.1,ssse3"))) void CompressWithShaInstructions(
    std::uint32_t* state, const unsigned char* blocks, std::size_t count) {
  const __m128i byte_swap = _mm_set_epi64x(0x0c0d0e0f08090a0bLL, 0x0405060700010203LL);
  __m128i dcba = _mm_loadu_si128(reinterpret_cast<const __m128i*>(state));
  __m128i hgfe = _mm_loadu_si128(reinterpret_cast<const __m128i*>(state + 4));
  dcba = _mm_shuffle_epi32(dcba, 0xB1);                   // lanes B A D C
  hgfe = _mm_shuffle_epi32(hgfe, 0x1B);                   // lanes H G F E
  __m128i abef = _mm_alignr_epi8(dcba, hgfe, 8);          // lanes F E B A
  __m128i cdgh = _mm_blend_epi16(hgfe, dcba, 0xF0);       // lanes H G D C
  for (std::size_t k = 0; k < count; ++k) {
    const unsigned char* block = blocks + 64 * k;
    const __m128i abef_before = abef, cdgh_before = cdgh;
    __m128i w[16];  // w[i]: message words 4i .. 4i + 3
    for (int i = 0; i < 16; ++i) {
      if (i < 4) {
        w[i] = _mm_shuffle_epi8(
            _mm_loadu_si128(reinterpret_cast<const __m128i*>(block + 16 * i)), byte_swap);
      } else {
        w[i] = _mm_sha256msg2_epu32(
            _mm_add_epi32(_mm_sha256msg1_epu32(w[i - 4], w[i - 3]),
                          _mm_alignr_epi8(w[i - 1], w[i - 2], 4)),
            w[i - 1]);
      }
      __m128i sum = _mm_add_epi32(
          w[i], _mm_loadu_si128(reinterpret_cast<const __m128i*>(&kRoundConstants[4 * i])));
      cdgh = _mm_sha256rnds2_epu32(cdgh, abef, sum);  // two rounds: the new (A, B, E, F)
      sum = _mm_shuffle_epi32(sum, 0x0E);
      abef = _mm_sha256rnds2_epu32(abef, cdgh, sum);  // and two more
    }
    abef = _mm_add_epi32(abef, abef_before);
    cdgh = _mm_add_epi32(cdgh, cdgh_before);
  }
  const __m128i feba = _mm_shuffle_epi32(abef, 0x1B);  // lanes A B E F
  const __m128i dchg = _mm_shuffle_epi32(cdgh, 0xB1);  // lanes G H C D
  _mm_storeu_si128(reinterpret_cast<__m128i*>(state), _mm_blend_epi16(feba, dchg, 0xF0));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(state + 4), _mm_alignr_epi8(dchg, feba, 8));
}
#endif

// Whether this CPU has the SHA instructions (computed once).
bool ShaInstructionsAvailable() {
#ifdef BORESIGHT_SHA_NI
  static const bool available = CpuHasShaInstructions();
  return available;
#else
  return false;
#endif
}

class Sha256 {
 public:
  explicit Sha256(bool use_cpu_extensions) : extensions_(use_cpu_extensions) {}

  void Add(const unsigned char* data, std::size_t size) {
    total_bytes_ += size;
    if (block_size_ > 0) {  // fill the pending block first
      const std::size_t take = std::min(size, 64 - block_size_);
      std::memcpy(block_ + block_size_, data, take);
      block_size_ += take;
      data += take;
      size -= take;
      if (block_size_ < 64) return;
      Compress(block_, 1);
      block_size_ = 0;
    }
    const std::size_t whole = size / 64;
    if (whole > 0) Compress(data, whole);
    data += 64 * whole;
    size -= 64 * whole;
    std::memcpy(block_, data, size);
    block_size_ = size;
  }

  std::string HexDigest() {
    const std::uint64_t total_bits = total_bytes_ * 8;
    unsigned char tail[72] = {0x80};  // the 1 bit, zeros up to 56 mod 64, the length in bits
    const std::size_t zeros = (block_size_ < 56 ? 56 : 120) - block_size_ - 1;
    for (int i = 0; i < 8; ++i) {
      tail[1 + zeros + i] = static_cast<unsigned char>(total_bits >> (56 - 8 * i));
    }
    Add(tail, 1 + zeros + 8);
    std::string hex;
    char buffer[9];
    for (std::uint32_t word : state_) {
      std::snprintf(buffer, sizeof(buffer), "%08x", word);
      hex += buffer;
    }
    return hex;
  }

 private:
  void Compress(const unsigned char* blocks, std::size_t count) {
#ifdef BORESIGHT_SHA_NI
    if (extensions_) {
      CompressWithShaInstructions(state_.data(), blocks, count);
      return;
    }
#endif
    for (std::size_t k = 0; k < count; ++k) CompressOne(blocks + 64 * k);
  }

  void CompressOne(const unsigned char* block) {
    std::uint32_t w[64];
    for (int i = 0; i < 16; ++i) {
      w[i] = (std::uint32_t(block[4 * i]) << 24) | (std::uint32_t(block[4 * i + 1]) << 16) |
             (std::uint32_t(block[4 * i + 2]) << 8) | std::uint32_t(block[4 * i + 3]);
    }
    for (int i = 16; i < 64; ++i) {
      const std::uint32_t s0 = RotateRight(w[i - 15], 7) ^ RotateRight(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const std::uint32_t s1 = RotateRight(w[i - 2], 17) ^ RotateRight(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    std::uint32_t a = state_[0], b = state_[1], c = state_[2], d = state_[3];
    std::uint32_t e = state_[4], f = state_[5], g = state_[6], h = state_[7];
    for (int i = 0; i < 64; ++i) {
      const std::uint32_t s1 = RotateRight(e, 6) ^ RotateRight(e, 11) ^ RotateRight(e, 25);
      const std::uint32_t choice = (e & f) ^ (~e & g);
      const std::uint32_t t1 = h + s1 + choice + kRoundConstants[i] + w[i];
      const std::uint32_t s0 = RotateRight(a, 2) ^ RotateRight(a, 13) ^ RotateRight(a, 22);
      const std::uint32_t majority = (a & b) ^ (a & c) ^ (b & c);
      const std::uint32_t t2 = s0 + majority;
      h = g; g = f; f = e; e = d + t1; d = c; c = b; b = a; a = t1 + t2;
    }
    state_[0] += a; state_[1] += b; state_[2] += c; state_[3] += d;
    state_[4] += e; state_[5] += f; state_[6] += g; state_[7] += h;
  }

  std::array<std::uint32_t, 8> state_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                         0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  unsigned char block_[64] = {};
  std::size_t block_size_ = 0;
  std::uint64_t total_bytes_ = 0;
  bool extensions_ = false;
};

}  // namespace

namespace detail {

bool Sha256CpuExtensionsAvailable() { return ShaInstructionsAvailable(); }

std::string Sha256OfBytesWith(const std::string& bytes, bool use_cpu_extensions) {
  Sha256 hash(use_cpu_extensions && ShaInstructionsAvailable());
  hash.Add(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
  return hash.HexDigest();
}

}  // namespace detail

std::string Sha256OfBytes(const std::string& bytes) {
  Sha256 hash(ShaInstructionsAvailable());
  hash.Add(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
  return hash.HexDigest();
}

std::string Sha256OfFile(const std::string& path, const std::atomic<bool>* stop) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(FileErrorMessage(path, "cannot open for reading"));
  Sha256 hash(ShaInstructionsAvailable());
  char buffer[1 << 16];
  while (in) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) throw Cancelled{};
    in.read(buffer, sizeof(buffer));
    hash.Add(reinterpret_cast<const unsigned char*>(buffer), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw Error(FileErrorMessage(path, "read error"));
  return hash.HexDigest();
}

}  // namespace boresight

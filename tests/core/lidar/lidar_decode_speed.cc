// Decoding speed of OpenLidarReader on a real capture, repeated to at least one second of
// work. Not a test (not registered with CTest):
//   lidar_decode_speed [capture.pcap] [min_seconds]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/lidar/lidar_reader.h"
#include "core/util/error.h"

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1]
                                    : std::string(BORESIGHT_SHARED_DATA_DIR) +
                                          "/veloview-testing/monterey-first-100-packets.pcap";
  const double min_seconds = argc > 2 ? std::atof(argv[2]) : 1.0;
  try {
    boresight::LidarReaderOptions options;
    options.min_range_m = 0.0;
    const auto start = std::chrono::steady_clock::now();
    double elapsed = 0.0;
    std::uint64_t points = 0, bytes = 0;
    int passes = 0;
    boresight::LidarPoints batch;
    while (elapsed < min_seconds) {
      auto reader = boresight::OpenLidarReader(path, options);
      while (reader->ReadBatch(&batch)) points += batch.size();
      bytes += reader->stats().bytes_read;
      ++passes;
      elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    std::printf("%s\n%d passes, %llu points in %.3f s: %.2f million points/s, %.1f MB/s\n",
                path.c_str(), passes, static_cast<unsigned long long>(points), elapsed,
                points / elapsed / 1e6, bytes / elapsed / 1e6);
  } catch (const boresight::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

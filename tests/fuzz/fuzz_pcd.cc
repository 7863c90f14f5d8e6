// libFuzzer target: the PCD reader (ParsePcd) and the pcd-sweeps LiDAR reader on one file
// (header, ascii / binary / binary_compressed data, our LZF decoder, time fields).
#include <cstddef>
#include <cstdint>
#include <memory>

#include "core/lidar/lidar_reader.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".pcd");
  try {
    boresight::LidarReaderOptions options;
    options.format = "pcd-sweeps";
    options.min_range_m = 0.0;
    options.max_range_m = 1e9;
    options.time_system = size % 2 == 0 ? "unix" : "gps-sow";
    std::unique_ptr<boresight::LidarReader> reader = boresight::OpenLidarReader(path, options);
    boresight::LidarPoints batch;
    while (reader->ReadBatch(&batch)) {
    }
    (void)reader->FractionRead();
  } catch (const boresight::Error&) {
  }
  return 0;
}

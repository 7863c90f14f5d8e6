// libFuzzer target: the PCD reader (ParsePcd) and the pcd-sweeps LiDAR reader on one file
// (header, ascii / binary / binary_compressed data, our LZF decoder, time fields).
#include <cstddef>
#include <cstdint>
#include <memory>

#include "core/lidar/lidar_reader.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"
#include "tests/fuzz/fuzz_lidar_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".pcd");
  boresight::LidarReaderOptions options = boresight::fuzz::EveryRange("pcd-sweeps");
  options.time_system = size % 2 == 0 ? "unix" : "gps-sow";
  boresight::fuzz::ReadEveryPoint(path, options);
  return 0;
}

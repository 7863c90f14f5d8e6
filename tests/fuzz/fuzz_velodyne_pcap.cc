// libFuzzer target: the Velodyne pcap reader (OpenLidarReader, "velodyne-pcap"), every batch.
#include <cstddef>
#include <cstdint>

#include "core/lidar/lidar_reader.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"
#include "tests/fuzz/fuzz_lidar_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".pcap");
  boresight::LidarReaderOptions options;
  // The first byte picks the model the decoder falls back on, to reach every table.
  static const char* kModels[] = {"VLP-16", "VLP-32C", "HDL-32E"};
  options.model = kModels[size > 0 ? data[0] % 3 : 0];
  options.keep_second_returns = size > 1 && (data[1] & 1) != 0;
  boresight::fuzz::ReadEveryPoint(path, options);
  return 0;
}

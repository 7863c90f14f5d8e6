// libFuzzer target: the Velodyne pcap reader (OpenLidarReader, "velodyne-pcap"), every batch.
#include <cstddef>
#include <cstdint>

#include "core/lidar/lidar_reader.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".pcap");
  try {
    boresight::LidarReaderOptions options;
    // The first byte picks the model the decoder falls back on, to reach every table.
    static const char* kModels[] = {"VLP-16", "VLP-32C", "HDL-32E"};
    options.model = kModels[size > 0 ? data[0] % 3 : 0];
    options.keep_second_returns = size > 1 && (data[1] & 1) != 0;
    auto reader = boresight::OpenLidarReader(path, options);
    boresight::LidarPoints batch;
    while (reader->ReadBatch(&batch)) {
    }
    (void)reader->stats().BriefReport();
    (void)reader->FractionRead();
  } catch (const boresight::Error&) {
  }
  return 0;
}

// libFuzzer target: the LAS reader (LasReader, small batches to exercise batch edges).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/flight/las_reader.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".las");
  try {
    boresight::LasReader reader(path);
    std::vector<boresight::LasPoint> batch;
    while (reader.ReadBatch(&batch, 7)) {
    }
    (void)reader.FractionRead();
  } catch (const boresight::Error&) {
  }
  return 0;
}

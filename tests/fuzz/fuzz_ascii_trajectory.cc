// libFuzzer target: the NovAtel / POSPac ASCII trajectory reader (ReadNovatelAscii).
#include <cstddef>
#include <cstdint>

#include "core/nav/ascii_trajectory.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".txt");
  try {
    (void)boresight::ReadNovatelAscii(path);
  } catch (const boresight::Error&) {
  }
  return 0;
}

// libFuzzer target: the Applanix SBET reader (ReadSbet).
#include <cstddef>
#include <cstdint>

#include "core/nav/sbet.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".out");
  try {
    (void)boresight::ReadSbet(path);
  } catch (const boresight::Error&) {
  }
  return 0;
}

// libFuzzer target: the ASCII trajectory readers, each input read three ways: by the header's
// column names (ReadNovatelAscii) and by the pospac-export and inertial-explorer presets
// (ReadAsciiTrajectory).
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
  for (const char* preset : {"pospac-export", "inertial-explorer"}) {
    boresight::AsciiColumnMap map;
    boresight::AsciiColumnMap::FromPreset(preset, &map);
    try {
      (void)boresight::ReadAsciiTrajectory(path, map);
    } catch (const boresight::Error&) {
    }
  }
  return 0;
}

// libFuzzer target: the calibration file reader (ParseCalibrationYaml).
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/pipeline/calibration_io.h"
#include "core/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)boresight::ParseCalibrationYaml(text, "calibration.yaml");
  } catch (const boresight::Error&) {
  }
  return 0;
}

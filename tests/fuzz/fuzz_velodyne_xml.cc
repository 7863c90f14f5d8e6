// libFuzzer target: the Velodyne / VeloView calibration XML reader (lidar.calibration_xml).
#include <cstddef>
#include <cstdint>

#include "core/lidar/velodyne_decoder.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".xml");
  try {
    (void)boresight::VelodyneCalibration::FromXmlFile(path);
  } catch (const boresight::Error&) {
  }
  return 0;
}

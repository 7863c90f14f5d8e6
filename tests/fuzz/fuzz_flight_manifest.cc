// libFuzzer target: the flight manifest reader (LoadFlightManifest). The manifest is written
// beside the files the seed corpus names (lidar.pcap, trajectory.out, VLP-16.xml), so inputs
// that name them get past the path checks to the keys after them.
#include <cstddef>
#include <cstdint>
#include <fstream>

#include "core/flight/flight_manifest.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool files_made = [] {
    for (const char* name : {"lidar.pcap", "trajectory.out", "VLP-16.xml"}) {
      std::ofstream(boresight::fuzz::InputFolder() + name) << "x";
    }
    return true;
  }();
  (void)files_made;
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".yaml");
  try {
    (void)boresight::LoadFlightManifest(path);
  } catch (const boresight::Error&) {
  }
  return 0;
}

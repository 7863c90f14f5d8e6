// libFuzzer target: the pose text trajectory reader (ReadPoseText), both layouts, then the
// trajectory built from its records.
#include <cstddef>
#include <cstdint>

#include "core/nav/pose_text.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".txt");
  static const boresight::LocalTangentFrame frame(
      boresight::Geodetic{boresight::DegToRad(31.0), boresight::DegToRad(121.5), 10.0});
  for (bool three_by_four : {false, true}) {
    boresight::PoseTextOptions options;
    options.three_by_four = three_by_four;
    options.time_system =
        size % 2 == 0 ? boresight::TimeSystem::kUnix : boresight::TimeSystem::kGpsSow;
    options.utc_offset_h = 8.0;
    try {
      std::vector<boresight::NavRecord> records = boresight::ReadPoseText(path, options, frame);
      if (records.size() >= 2) (void)boresight::Trajectory(records, path, frame);
    } catch (const boresight::Error&) {
    }
  }
  return 0;
}

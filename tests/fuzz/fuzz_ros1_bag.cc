// libFuzzer target: ROS 1 bags (librosbag's container reading, our message decoding): the
// LiDAR reader on the bag's LiDAR topic and the pose reader on its trajectory topic.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "core/lidar/lidar_reader.h"
#include "core/lidar/ros_bag_readers.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"
#include "tests/fuzz/fuzz_lidar_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".bag");
  boresight::fuzz::ReadEveryPoint(path, boresight::fuzz::EveryRange("ros1-bag"));
  try {
    boresight::RosPoseOptions options;
    (void)boresight::ReadRosBagPoses(path, options);
  } catch (const boresight::Error&) {
  }
  try {
    boresight::RosPoseOptions options;
    options.parent_frame = "map";
    options.child_frame = "base_link";
    (void)boresight::ReadRosBagPoses(path, options);
  } catch (const boresight::Error&) {
  }
  return 0;
}

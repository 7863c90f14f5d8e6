// libFuzzer target: ROS 1 bags (librosbag's container reading, our message decoding): the
// LiDAR reader on the bag's LiDAR topic and the pose reader on its trajectory topic.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "core/lidar/lidar_reader.h"
#include "core/lidar/ros_bag_readers.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".bag");
  try {
    boresight::LidarReaderOptions options;
    options.format = "ros1-bag";
    options.min_range_m = 0.0;
    options.max_range_m = 1e9;
    std::unique_ptr<boresight::LidarReader> reader = boresight::OpenLidarReader(path, options);
    boresight::LidarPoints batch;
    while (reader->ReadBatch(&batch)) {
    }
  } catch (const boresight::Error&) {
  }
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

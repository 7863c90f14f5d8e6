// libFuzzer target: ROS 2 bags (.db3: SQLite's reading of the file, our CDR decoding): the
// LiDAR reader on the bag's LiDAR topic and the pose reader on its trajectory topic (Odometry,
// a TF pair, NavSatFix + Imu).
#include <cstddef>
#include <cstdint>
#include <memory>

#include "core/geometry/geodesy.h"
#include "core/lidar/lidar_reader.h"
#include "core/lidar/ros_bag_readers.h"
#include "core/util/error.h"
#include "tests/fuzz/fuzz_input_file.h"
#include "tests/fuzz/fuzz_lidar_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = boresight::fuzz::WriteInputFile(data, size, ".db3");
  boresight::fuzz::ReadEveryPoint(path, boresight::fuzz::EveryRange("ros2-bag"));
  const boresight::LocalTangentFrame frame(boresight::Geodetic{0.5, 2.0, 10.0});
  for (int variant = 0; variant < 3; ++variant) {
    try {
      boresight::RosPoseOptions options;
      options.format = "ros2-bag";
      options.frame = &frame;
      if (variant == 1) {
        options.parent_frame = "map";
        options.child_frame = "base_link";
      } else if (variant == 2) {
        options.topic = "/fix";
      }
      (void)boresight::ReadRosBagPoses(path, options);
    } catch (const boresight::Error&) {
    }
  }
  return 0;
}

// ROS 2 bags that are not what they should be: no matching topic, a message that does not
// decode (garbage, cut short, an unknown CDR encapsulation), a cloud without per-point times,
// a trajectory with a gap, not a bag, a compressed bag, a .db3 cut short or overwritten. Each
// is an Error naming the file, the topic and the problem.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/lidar/ros2_bag.h"
#include "core/lidar/ros_bag_readers.h"
#include "tests/core/lidar/ros_bag_test_util.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr std::int64_t kT0Ns = 1750000000000000000;

std::string ReadBytes(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  std::string s(static_cast<std::size_t>(fs::file_size(path)), '\0');
  s.resize(std::fread(s.data(), 1, s.size(), f));
  std::fclose(f);
  return s;
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

TEST(Ros2BagTest, BadRos2BagsAndTopicsAreClearErrors) {
  std::vector<TestMessage> messages;
  RosPointCloud2 cloud;
  cloud.header.stamp = RosTime::FromNanoseconds(kT0Ns);
  cloud.fields = {{"x", ScalarType::kFloat32, 0, 1},
                  {"y", ScalarType::kFloat32, 4, 1},
                  {"z", ScalarType::kFloat32, 8, 1}};
  cloud.point_step = 12;
  cloud.width = 2;
  cloud.row_step = 24;
  cloud.data.assign(24, 0);
  // A cloud without per-point times.
  messages.push_back({"/velodyne_points", kT0Ns, &RosPointCloud2Type(),
                      [cloud](RosWire w) { return EncodePointCloud2(cloud, w); }});
  // Bytes that are not a PointCloud2; a PointCloud2 cut short; an unknown CDR encapsulation.
  messages.push_back({"/garbage", kT0Ns, &RosPointCloud2Type(),
                      [](RosWire) { return std::vector<std::uint8_t>{0, 1, 0, 0, 0xff, 0xff}; }});
  messages.push_back({"/cut", kT0Ns, &RosPointCloud2Type(), [cloud](RosWire w) {
                        std::vector<std::uint8_t> b = EncodePointCloud2(cloud, w);
                        b.resize(b.size() - 10);
                        return b;
                      }});
  messages.push_back({"/xcdr2", kT0Ns, &RosPointCloud2Type(), [cloud](RosWire w) {
                        std::vector<std::uint8_t> b = EncodePointCloud2(cloud, w);
                        b[1] = 0x07;  // XCDR2 little-endian
                        return b;
                      }});
  // A pose stream with a 0.8 s gap.
  for (int j = 0; j < 20; ++j) {
    RosStampedPose p;
    const std::int64_t ns = kT0Ns + (j < 10 ? j : j + 40) * 20000000ll;
    p.header.stamp = RosTime::FromNanoseconds(ns);
    p.position = Eigen::Vector3d(0.1 * j, 0, 0);
    messages.push_back(
        {"/odom", ns, &RosOdometryType(), [p](RosWire w) { return EncodeOdometry(p, w); }});
  }
  WriteBag("ros2-bag", "bad_ros2", messages);
  LidarReaderOptions options = BagOptions();
  auto read_all = [&](const std::string& topic) {
    options.topic = topic;
    ReadAll("bad_ros2", options);
  };
  EXPECT_THAT(
      ErrorOf([&] { read_all("/velodyne_points"); }),
      AllOf(HasSubstr("bad_ros2"), HasSubstr("topic /velodyne_points"),
            HasSubstr("no per-point time field"), HasSubstr("x:float32 y:float32 z:float32")));
  EXPECT_THAT(ErrorOf([&] { read_all("/garbage"); }),
              AllOf(HasSubstr("bad_ros2"), HasSubstr("topic /garbage"),
                    HasSubstr("does not decode as sensor_msgs/PointCloud2")));
  EXPECT_THAT(
      ErrorOf([&] { read_all("/cut"); }),
      AllOf(HasSubstr("topic /cut"), HasSubstr("does not decode as sensor_msgs/PointCloud2"),
            HasSubstr("more than the message holds")));
  EXPECT_THAT(ErrorOf([&] { read_all("/xcdr2"); }),
              AllOf(HasSubstr("bad_ros2"), HasSubstr("topic /xcdr2"),
                    HasSubstr("unknown CDR encapsulation 0x0007")));
  EXPECT_THAT(ErrorOf([&] { read_all("/missing"); }),
              AllOf(HasSubstr("bad_ros2"), HasSubstr("no topic /missing (lidar.topic)"),
                    HasSubstr("/odom (nav_msgs/msg/Odometry)")));
  EXPECT_THAT(ErrorOf([&] { read_all(""); }),
              AllOf(HasSubstr("several LiDAR topics"), HasSubstr("lidar.topic")));
  RosPoseOptions poses;
  poses.format = "ros2-bag";
  EXPECT_THAT(ErrorOf([&] { ReadRosBagPoses("bad_ros2", poses); }),
              AllOf(HasSubstr("bad_ros2"), HasSubstr("topic /odom (nav_msgs/msg/Odometry)"),
                    HasSubstr("1 gaps longer than 0.500 s between poses"),
                    HasSubstr("the longest 0.820 s")));
  poses.topic = "/imu";
  EXPECT_THAT(ErrorOf([&] { ReadRosBagPoses("bad_ros2", poses); }),
              AllOf(HasSubstr("bad_ros2"), HasSubstr("no topic /imu (trajectory.topic)")));

  // Not a bag; an empty folder; a compressed bag.
  EXPECT_THAT(ErrorOf([] { Ros2BagReader bag(std::string(BORESIGHT_SOURCE_DIR) + "/README.md"); }),
              AllOf(HasSubstr("README.md"), HasSubstr("no SQLite header")));
  fs::create_directories("empty_ros2");
  EXPECT_THAT(ErrorOf([] { Ros2BagReader bag("empty_ros2"); }),
              AllOf(HasSubstr("empty_ros2"), HasSubstr("neither metadata.yaml nor .db3")));
  fs::create_directories("zstd_ros2");
  WriteBytes("zstd_ros2/metadata.yaml",
             "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
             "  compression_format: zstd\n  compression_mode: FILE\n"
             "  relative_file_paths: [zstd_ros2_0.db3.zstd]\n");
  EXPECT_THAT(ErrorOf([] { Ros2BagReader bag("zstd_ros2"); }),
              AllOf(HasSubstr("metadata.yaml"), HasSubstr("compressed bag (zstd)")));

  // A .db3 cut short, at several lengths; its schema page overwritten.
  const std::string db3 = Ros2BagReader("bad_ros2").db3_files()[0];
  const std::string bytes = ReadBytes(db3);
  for (std::size_t keep :
       {bytes.size() - 100, bytes.size() / 2, std::size_t{4096}, std::size_t{50}}) {
    WriteBytes("cut.db3", bytes.substr(0, keep));
    EXPECT_THAT(ErrorOf([&] {
                  options.topic = "/velodyne_points";
                  ReadAll("cut.db3", options);
                }),
                AllOf(HasSubstr("cut.db3"), HasSubstr("truncated ROS 2 bag")))
        << keep;
  }
  std::string corrupt = bytes;
  for (std::size_t i = 100; i < 4096; ++i) corrupt[i] = static_cast<char>(0xa5);
  WriteBytes("corrupt.db3", corrupt);
  EXPECT_THAT(ErrorOf([&] { ReadAll("corrupt.db3", options); }),
              AllOf(HasSubstr("corrupt.db3"), HasSubstr("ROS 2 bag")));
}

}  // namespace
}  // namespace boresight

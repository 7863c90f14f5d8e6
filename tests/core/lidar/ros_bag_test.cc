// ROS 1 bags: one written by an independent tool (Debian's python3-rosbag, bz2 chunks,
// tests/data/ros/make_python_bag.py) read against the values its script put in; our own
// writer's bags; message decoding and bad input.
#include "core/lidar/ros_bag.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>

#include "core/lidar/pcap_stream.h"
#include "core/lidar/ros_bag_readers.h"
#include "core/lidar/ros_messages.h"
#include "core/lidar/velodyne_packet.h"
#include "core/util/error.h"
#include "tests/core/lidar/ros_bag_test_util.h"

namespace boresight {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kPythonBag =
    std::string(BORESIGHT_SOURCE_DIR) + "/tests/data/ros/python_rosbag_ouster.bag";
// 1750000000 Unix s = 2025-06-15 15:06:40 UTC, a Sunday: + 18 leap s into GPS week 2371.
const double kT0GpsSow = GpsSecondsOfWeek(1750000000.0, TimeSystem::kUnix, 18);

TEST(RosBagTest, ABagWrittenByPythonRosbagListsItsTopics) {
  if (!RosBagSupported()) GTEST_SKIP() << "built without librosbag";
  RosBagReader bag(kPythonBag);
  ASSERT_EQ(bag.topics().size(), 3u);
  EXPECT_EQ(bag.topics()[0].topic, "/odom");
  EXPECT_EQ(bag.topics()[0].type, "nav_msgs/Odometry");
  EXPECT_EQ(bag.topics()[0].md5, RosOdometryType().md5);  // genpy's MD5 = ours
  EXPECT_EQ(bag.topics()[0].messages, 31u);
  EXPECT_NEAR(bag.topics()[0].first_time_unix_s, 1749999999.9, 1e-6);
  EXPECT_NEAR(bag.topics()[0].last_time_unix_s, 1750000000.5, 1e-6);
  EXPECT_EQ(bag.topics()[1].topic, "/os_cloud_node/points");
  EXPECT_EQ(bag.topics()[1].md5, RosPointCloud2Type().md5);
  EXPECT_EQ(bag.topics()[1].messages, 3u);
  EXPECT_EQ(bag.topics()[2].md5, RosTfMessageType().md5);
  const std::string listing = DescribeRosBag(bag);
  EXPECT_THAT(listing, AllOf(HasSubstr("3 topics, 65 messages"), HasSubstr("/os_cloud_node/points"),
                             HasSubstr("sensor_msgs/PointCloud2"), HasSubstr("0.600")));
}

TEST(RosBagTest, OusterCloudsReadWithTheirPerPointTimes) {
  if (!RosBagSupported()) GTEST_SKIP() << "built without librosbag";
  std::unique_ptr<LidarReader> reader = OpenLidarReader(kPythonBag, BagOptions("ros1-bag"));
  LidarPoints batch;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(reader->ReadBatch(&batch)) << k;
    ASSERT_EQ(batch.size(), k == 1 ? 63u : 64u) << "the NaN point is dropped";
    const LidarPoint& first = batch.front();
    const LidarPoint& last = batch.back();
    EXPECT_NEAR(first.time_gps_sow, kT0GpsSow + 0.1 * k, 1e-9);
    EXPECT_NEAR(last.time_gps_sow, kT0GpsSow + 0.1 * k + 63 * 1562500e-9, 1e-9);
    EXPECT_FLOAT_EQ(last.point_in_lidar_m.x(), 10 + 63 * 0.25f);
    EXPECT_FLOAT_EQ(last.point_in_lidar_m.y(), -2.0f + k);
    EXPECT_EQ(last.laser_id, 63 % 16);
    EXPECT_EQ(last.intensity, 63);
  }
  EXPECT_FALSE(reader->ReadBatch(&batch));
  EXPECT_EQ(reader->stats().points, 191u);
  EXPECT_DOUBLE_EQ(reader->FractionRead(), 1.0);
  EXPECT_THAT(reader->stats().notes, HasSubstr("'t' (uint32, ns relative"));
}

TEST(RosBagTest, OdometryAndTfPairsGiveTheSamePoses) {
  if (!RosBagSupported()) GTEST_SKIP() << "built without librosbag";
  std::string topic;
  const std::vector<StampedPose> odom = ReadRosBagPoses(kPythonBag, RosPoseOptions(), &topic);
  EXPECT_EQ(topic, "/odom");  // the only Odometry topic
  RosPoseOptions tf;
  tf.parent_frame = "map";
  tf.child_frame = "base_link";
  const std::vector<StampedPose> from_tf = ReadRosBagPoses(kPythonBag, tf, &topic);
  EXPECT_EQ(topic, "/tf");
  ASSERT_EQ(odom.size(), 31u);
  ASSERT_EQ(from_tf.size(), 31u);
  for (std::size_t j = 0; j < odom.size(); ++j) {
    const double t = -0.1 + 0.02 * j;
    EXPECT_NEAR(odom[j].time_gps_sow, kT0GpsSow + t, 1e-9);
    EXPECT_NEAR(odom[j].local_from_body.translation.x(), 2.0 * t, 1e-9);
    EXPECT_EQ(odom[j].time_gps_sow, from_tf[j].time_gps_sow);
    EXPECT_EQ(odom[j].local_from_body.translation, from_tf[j].local_from_body.translation);
  }
  // PoseStamped (here written by our writer), and a pose stream with a gap.
  {
    RosBagWriter bag("pose_stamped.bag");
    const RosMessageType& type = RosPoseStampedType();
    for (int j = 0; j < 20; ++j) {
      RosStampedPose p;
      const std::int64_t ns = 1750000000000000000 + (j < 10 ? j : j + 40) * 20000000ll;
      p.header.stamp = RosTime::FromNanoseconds(ns);
      p.header.frame_id = "world";
      p.position = Eigen::Vector3d(0.1 * j, -0.2 * j, 50.0);
      p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * j, Eigen::Vector3d::UnitZ()));
      bag.Write("/pose", ns, type.name, type.md5, type.definition, EncodePoseStamped(p));
    }
  }
  RosPoseOptions stamped;
  stamped.max_gap_s = 1.0;
  const std::vector<StampedPose> poses = ReadRosBagPoses("pose_stamped.bag", stamped, &topic);
  EXPECT_EQ(topic, "/pose");
  ASSERT_EQ(poses.size(), 20u);
  EXPECT_NEAR(poses[19].local_from_body.translation.x(), 1.9, 1e-12);
  EXPECT_NEAR(poses[19].time_gps_sow - poses[0].time_gps_sow, 59 * 0.02, 1e-9);
  stamped.max_gap_s = 0.5;  // the 0.82 s hole between poses 9 and 10
  EXPECT_THAT(ErrorOf([&] { ReadRosBagPoses("pose_stamped.bag", stamped); }),
              AllOf(HasSubstr("pose_stamped.bag"), HasSubstr("topic /pose"),
                    HasSubstr("1 gaps longer than 0.500 s"), HasSubstr("the longest 0.820 s")));

  // The other pair of the same messages.
  tf.parent_frame = "base_link";
  tf.child_frame = "os_sensor";
  EXPECT_EQ(ReadRosBagPoses(kPythonBag, tf).size(), 31u);
}

TEST(RosBagTest, BadBagsAndTopicsAreClearErrors) {
  if (!RosBagSupported()) GTEST_SKIP() << "built without librosbag";
  // A cloud without per-point times.
  {
    RosBagWriter bag("no_time.bag");
    RosPointCloud2 cloud;
    cloud.header.stamp = RosTime::FromNanoseconds(1750000000000000000);
    cloud.fields = {{"x", ScalarType::kFloat32, 0, 1},
                    {"y", ScalarType::kFloat32, 4, 1},
                    {"z", ScalarType::kFloat32, 8, 1}};
    cloud.point_step = 12;
    cloud.width = 2;
    cloud.row_step = 24;
    cloud.data.assign(24, 0);
    const RosMessageType& type = RosPointCloud2Type();
    bag.Write("/velodyne_points", 1750000000000000000, type.name, type.md5, type.definition,
              EncodePointCloud2(cloud));
    // A cloud whose data is shorter than its width says.
    cloud.fields.push_back({"time", ScalarType::kFloat32, 12, 1});
    cloud.point_step = 16;
    cloud.row_step = 32;
    bag.Write("/short", 1750000000000000000, type.name, type.md5, type.definition,
              EncodePointCloud2(cloud));
    // Bytes that are not a PointCloud2 at all.
    bag.Write("/garbage", 1750000000000000000, type.name, type.md5, type.definition,
              std::vector<std::uint8_t>(10, 0xff));
  }
  LidarReaderOptions options = BagOptions("ros1-bag");
  auto read_all = [&](const std::string& topic) {
    options.topic = topic;
    auto reader = OpenLidarReader("no_time.bag", options);
    LidarPoints batch;
    while (reader->ReadBatch(&batch)) {
    }
  };
  EXPECT_THAT(
      ErrorOf([&] { read_all("/velodyne_points"); }),
      AllOf(HasSubstr("no_time.bag"), HasSubstr("topic /velodyne_points"),
            HasSubstr("no per-point time field"), HasSubstr("x:float32 y:float32 z:float32")));
  EXPECT_THAT(ErrorOf([&] { read_all("/short"); }),
              AllOf(HasSubstr("topic /short"), HasSubstr("do not fit in its 24 data bytes")));
  EXPECT_THAT(
      ErrorOf([&] { read_all("/garbage"); }),
      AllOf(HasSubstr("topic /garbage"), HasSubstr("does not decode as sensor_msgs/PointCloud2")));
  EXPECT_THAT(ErrorOf([&] { read_all(""); }),
              AllOf(HasSubstr("several LiDAR topics"), HasSubstr("lidar.topic")));
  EXPECT_THAT(ErrorOf([&] { ReadRosBagPoses("no_time.bag", RosPoseOptions()); }),
              AllOf(HasSubstr("no_time.bag"), HasSubstr("no trajectory topic"),
                    HasSubstr("/short (sensor_msgs/PointCloud2)")));
  // Not a bag; a bag cut short.
  EXPECT_THAT(ErrorOf([&] { RosBagReader bag(std::string(BORESIGHT_SOURCE_DIR) + "/README.md"); }),
              AllOf(HasSubstr("README.md"), HasSubstr("not a ROS 1 bag")));
  const std::string bytes = [] {
    std::FILE* f = std::fopen(kPythonBag.c_str(), "rb");
    std::string s(20000, '\0');
    s.resize(std::fread(s.data(), 1, s.size(), f));
    std::fclose(f);
    return s;
  }();
  for (std::size_t keep : {bytes.size() - 100, bytes.size() / 2, std::size_t{100}}) {
    std::FILE* f = std::fopen("cut.bag", "wb");
    std::fwrite(bytes.data(), 1, keep, f);
    std::fclose(f);
    EXPECT_THAT(ErrorOf([&] {
                  auto reader = OpenLidarReader("cut.bag", BagOptions("ros1-bag"));
                  LidarPoints batch;
                  while (reader->ReadBatch(&batch)) {
                  }
                }),
                AllOf(HasSubstr("cut.bag"), HasSubstr("at byte"),
                      HasSubstr("corrupt or truncated ROS bag")))
        << keep;
  }
  // A record length that claims gigabytes (like the fuzzer's input that made librosbag
  // allocate 2.3 GB): the bag header record's header length, right after the version line.
  std::string big = bytes;
  const std::uint32_t huge = 0x8a000000u;
  std::memcpy(big.data() + 13, &huge, 4);
  std::FILE* f = std::fopen("huge.bag", "wb");
  std::fwrite(big.data(), 1, big.size(), f);
  std::fclose(f);
  EXPECT_THAT(ErrorOf([] { RosBagReader bag("huge.bag"); }),
              AllOf(HasSubstr("huge.bag: at byte 13"), HasSubstr("does not fit")));
}

// Real Velodyne captures written by our writer into a bag as VelodyneScan messages (each packet
// stamped with its pcap record time, as a driver stamps it with the system clock) read back as
// the pcap reader reads the capture.
TEST(RosBagTest, RealVelodyneCapturesReadBackIdenticallyFromABag) {
  if (!RosBagSupported()) GTEST_SKIP() << "built without librosbag";
  const std::string real = BORESIGHT_REAL_DATA_DIR;
  struct Case {
    std::string pcap, model;
  };
  for (const Case& c : {Case{real + "/mrpt-velodyne/sample_velodyne_vlp16_gps.pcap", "VLP-16"},
                        Case{real + "/mrpt-velodyne/sample_velodyne_hdl32.pcap", "HDL-32E"},
                        Case{real + "/rust-lidar-utils/velodyne_vlp32.pcap", "VLP-32C"}}) {
    const std::string bag_path = "real_" + c.model + ".bag";
    const std::uint64_t packets = WriteCaptureAsVelodyneScans("ros1-bag", c.pcap, bag_path);
    ExpectBagReadsAsTheCapture("ros1-bag", c.pcap, c.model, bag_path, packets);
  }
}

TEST(RosBagTest, MessagesRoundTripThroughOurEncoders) {
  RosStampedPose pose;
  pose.header.seq = 7;
  pose.header.stamp = RosTime::FromNanoseconds(1750000000123456789);
  pose.header.frame_id = "odom";
  pose.child_frame_id = "base_link";
  pose.position = Eigen::Vector3d(1.5, -2.25, 30.125);
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const RosStampedPose odom = DecodeOdometry(EncodeOdometry(pose));
  EXPECT_EQ(odom.header.stamp.Nanoseconds(), 1750000000123456789);
  EXPECT_EQ(odom.child_frame_id, "base_link");
  EXPECT_EQ(odom.position, pose.position);
  EXPECT_EQ(odom.orientation.coeffs(), pose.orientation.coeffs());
  const RosStampedPose stamped = DecodePoseStamped(EncodePoseStamped(pose));
  EXPECT_EQ(stamped.position, pose.position);
  const std::vector<RosStampedPose> tf = DecodeTfMessage(EncodeTfMessage({pose, pose}));
  ASSERT_EQ(tf.size(), 2u);
  EXPECT_EQ(tf[1].header.frame_id, "odom");
  // Truncated and over-long messages.
  std::vector<std::uint8_t> bytes = EncodeOdometry(pose);
  bytes.pop_back();
  EXPECT_THROW(DecodeOdometry(bytes), RosDecodeError);
  bytes.push_back(0);
  bytes.push_back(0);
  EXPECT_THROW(DecodeOdometry(bytes), RosDecodeError);
  std::vector<std::uint8_t> huge_array = {0xff, 0xff, 0xff, 0x7f};
  EXPECT_THROW(DecodeTfMessage(huge_array), RosDecodeError);
}

}  // namespace
}  // namespace boresight

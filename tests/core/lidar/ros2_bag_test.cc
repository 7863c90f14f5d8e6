// ROS 2 bags: one assembled independently (Python's sqlite3 + struct, CDR by hand,
// tests/data/ros/make_python_ros2_bag.py) read against the values its script put in; our own
// writer's bags (the real Velodyne captures as VelodyneScan); CDR round trips of every message
// type in both byte orders; NavSatFix + Imu trajectories from ROS 1 and ROS 2 bags. Bad input:
// ros2_bag_bad_input_test.cc.
#include "core/lidar/ros2_bag.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include "core/lidar/pcap_stream.h"
#include "core/lidar/ros_bag.h"
#include "core/lidar/ros_bag_readers.h"
#include "core/lidar/ros_messages.h"
#include "core/lidar/velodyne_packet.h"
#include "core/util/error.h"
#include "tests/core/lidar/ros_bag_test_util.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kPythonBag =
    std::string(BORESIGHT_SOURCE_DIR) + "/tests/data/ros/python_sqlite_ros2";
constexpr std::int64_t kT0Ns = 1750000000000000000;
// 1750000000 Unix s = 2025-06-15 15:06:40 UTC, a Sunday: + 18 leap s into GPS week 2371.
const double kT0GpsSow = GpsSecondsOfWeek(1750000000.0, TimeSystem::kUnix, 18);

TEST(Ros2BagTest, CdrMessagesRoundTripInBothByteOrders) {
  RosStampedPose pose;
  pose.header.stamp = RosTime::FromNanoseconds(kT0Ns + 123456789);
  pose.header.frame_id = "odom";
  pose.child_frame_id = "base_link";
  pose.position = Eigen::Vector3d(1.5, -2.25, 30.125);
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  RosNavSatFix fix;
  fix.header = pose.header;
  fix.status = 2;
  fix.service = 9;
  fix.latitude_deg = 31.25;
  fix.longitude_deg = -121.5;
  fix.altitude_m = 42.75;
  fix.position_covariance = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  fix.position_covariance_type = 3;
  RosImu imu;
  imu.header = pose.header;
  imu.orientation = pose.orientation;
  imu.orientation_covariance[4] = 0.5;
  imu.angular_velocity_rad_s = Eigen::Vector3d(0.1, 0.2, 0.3);
  imu.linear_acceleration_m_s2 = Eigen::Vector3d(-1, 0, 9.81);
  imu.linear_acceleration_covariance[8] = 0.25;
  RosPointCloud2 cloud;
  cloud.header = pose.header;
  cloud.fields = {{"x", ScalarType::kFloat32, 0, 1}, {"t", ScalarType::kUint32, 4, 1}};
  cloud.point_step = 8;
  cloud.width = 3;
  cloud.row_step = 24;
  for (int i = 0; i < 24; ++i) cloud.data.push_back(static_cast<std::uint8_t>(i * 7));
  const std::vector<std::vector<std::uint8_t>> packets = {
      std::vector<std::uint8_t>(kVelodynePacketBytes, 0x11),
      std::vector<std::uint8_t>(kVelodynePacketBytes, 0x22)};
  const std::vector<RosTime> stamps = {RosTime::FromNanoseconds(kT0Ns),
                                       RosTime::FromNanoseconds(kT0Ns + 1327)};

  for (RosWire wire : {RosWire::kCdrLittleEndian, RosWire::kCdrBigEndian}) {
    SCOPED_TRACE(wire == RosWire::kCdrBigEndian ? "big-endian" : "little-endian");
    const RosStampedPose odom = DecodeOdometry(EncodeOdometry(pose, wire), wire);
    EXPECT_EQ(odom.header.stamp.Nanoseconds(), kT0Ns + 123456789);
    EXPECT_EQ(odom.header.frame_id, "odom");
    EXPECT_EQ(odom.child_frame_id, "base_link");
    EXPECT_EQ(odom.position, pose.position);
    EXPECT_EQ(odom.orientation.coeffs(), pose.orientation.coeffs());
    // The layout: encapsulation header, then stamp 8, "odom\0" with its length 9 (to 17),
    // padding to 24 for the float64s, 7 of them: 4 + 80 bytes.
    const std::vector<std::uint8_t> stamped = EncodePoseStamped(pose, wire);
    ASSERT_EQ(stamped.size(), 84u);
    EXPECT_EQ(stamped[1], wire == RosWire::kCdrBigEndian ? 0 : 1);
    EXPECT_EQ(DecodePoseStamped(stamped, wire).position, pose.position);
    const RosStampedPose transform =
        DecodeTransformStamped(EncodeTransformStamped(pose, wire), wire);
    EXPECT_EQ(transform.child_frame_id, "base_link");
    EXPECT_EQ(transform.orientation.coeffs(), pose.orientation.coeffs());
    const std::vector<RosStampedPose> tf =
        DecodeTfMessage(EncodeTfMessage({pose, odom}, wire), wire);
    ASSERT_EQ(tf.size(), 2u);
    EXPECT_EQ(tf[1].position, pose.position);

    const RosNavSatFix f = DecodeNavSatFix(EncodeNavSatFix(fix, wire), wire);
    EXPECT_EQ(f.status, 2);
    EXPECT_EQ(f.service, 9);
    EXPECT_EQ(f.latitude_deg, 31.25);
    EXPECT_EQ(f.longitude_deg, -121.5);
    EXPECT_EQ(f.altitude_m, 42.75);
    EXPECT_EQ(f.position_covariance, fix.position_covariance);
    EXPECT_EQ(f.position_covariance_type, 3);
    const RosImu i = DecodeImu(EncodeImu(imu, wire), wire);
    EXPECT_EQ(i.orientation.coeffs(), imu.orientation.coeffs());
    EXPECT_EQ(i.orientation_covariance, imu.orientation_covariance);
    EXPECT_EQ(i.angular_velocity_rad_s, imu.angular_velocity_rad_s);
    EXPECT_EQ(i.linear_acceleration_m_s2, imu.linear_acceleration_m_s2);
    EXPECT_EQ(i.linear_acceleration_covariance, imu.linear_acceleration_covariance);

    const RosPointCloud2 c = DecodePointCloud2(EncodePointCloud2(cloud, wire), wire);
    ASSERT_EQ(c.fields.size(), 2u);
    EXPECT_EQ(c.fields[1].name, "t");
    EXPECT_EQ(c.fields[1].type, ScalarType::kUint32);
    EXPECT_EQ(c.fields[1].offset, 4u);
    EXPECT_EQ(c.width, 3u);
    EXPECT_EQ(c.row_step, 24u);
    EXPECT_EQ(c.data, cloud.data);

    const std::vector<std::uint8_t> scan_bytes =
        EncodeVelodyneScan(pose.header, stamps, packets, wire);
    const RosVelodyneScan scan = DecodeVelodyneScan(scan_bytes, wire);
    ASSERT_EQ(scan.packets.size(), 2u);
    EXPECT_EQ(scan.packets[1].stamp.Nanoseconds(), kT0Ns + 1327);
    EXPECT_EQ(scan.packets[1].data[1205], 0x22);
    EXPECT_EQ(scan.packets[0].data[0], 0x11);

    // Truncated, over-long by more than CDR's padding, and over-long arrays.
    std::vector<std::uint8_t> bytes = EncodeOdometry(pose, wire);
    bytes.pop_back();
    EXPECT_THROW(DecodeOdometry(bytes, wire), RosDecodeError);
    bytes.insert(bytes.end(), 5, 0);
    EXPECT_THROW(DecodeOdometry(bytes, wire), RosDecodeError);
    std::vector<std::uint8_t> huge_array = EncodeTfMessage({}, wire);
    for (int k = 4; k < 8; ++k) huge_array[k] = 0x7f;
    EXPECT_THROW(DecodeTfMessage(huge_array, wire), RosDecodeError);
  }
  // Up to 3 bytes of trailing padding are CDR's.
  std::vector<std::uint8_t> padded = EncodeNavSatFix(fix, RosWire::kCdrLittleEndian);
  padded.insert(padded.end(), 3, 0);
  EXPECT_EQ(DecodeNavSatFix(padded, RosWire::kCdrLittleEndian).altitude_m, 42.75);
  // Encapsulations other than plain CDR (here PL_CDR little-endian, 0x0003) are refused.
  std::vector<std::uint8_t> parameter_list = EncodeOdometry(pose, RosWire::kCdrLittleEndian);
  parameter_list[1] = 0x03;
  try {
    DecodeOdometry(parameter_list, RosWire::kCdrLittleEndian);
    ADD_FAILURE() << "no error";
  } catch (const RosDecodeError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown CDR encapsulation 0x0003"));
  }
  EXPECT_THROW(DecodeImu({0x00, 0x01}, RosWire::kCdrLittleEndian), RosDecodeError);
  // ROS 1 and ROS 2 type names.
  EXPECT_EQ(RosTypeWithoutMsg("sensor_msgs/msg/NavSatFix"), "sensor_msgs/NavSatFix");
  EXPECT_EQ(RosTypeWithoutMsg(RosImuType().ros2_name), RosImuType().name);
}

TEST(Ros2BagTest, ABagAssembledByPythonListsItsTopics) {
  Ros2BagReader bag(kPythonBag);
  ASSERT_EQ(bag.topics().size(), 6u);
  EXPECT_EQ(bag.topics()[0].topic, "/fix");
  EXPECT_EQ(bag.topics()[0].type, "sensor_msgs/msg/NavSatFix");
  EXPECT_EQ(bag.topics()[0].messages, 7u);
  EXPECT_EQ(bag.topics()[1].topic, "/hesai/pandar");
  EXPECT_EQ(bag.topics()[1].messages, 3u);
  EXPECT_NEAR(bag.topics()[1].first_time_unix_s, 1750000000.0, 1e-6);
  EXPECT_NEAR(bag.topics()[1].last_time_unix_s, 1750000000.2, 1e-6);
  EXPECT_EQ(bag.topics()[2].topic, "/imu");
  EXPECT_EQ(bag.topics()[2].messages, 61u);
  EXPECT_EQ(bag.topics()[3].topic, "/odom");
  EXPECT_NEAR(bag.topics()[3].first_time_unix_s, 1749999999.9, 1e-6);
  EXPECT_NEAR(bag.topics()[3].last_time_unix_s, 1750000000.5, 1e-6);
  ASSERT_EQ(bag.db3_files().size(), 1u);
  EXPECT_THAT(
      DescribeRosBag(bag),
      AllOf(HasSubstr("ROS 2 bag"), HasSubstr("6 topics, 136 messages"), HasSubstr("/hesai/pandar"),
            HasSubstr("sensor_msgs/msg/PointCloud2"), HasSubstr("0.600")));
  // The .db3 alone reads as the same bag.
  Ros2BagReader db3(bag.db3_files()[0]);
  EXPECT_EQ(db3.topics().size(), 6u);
  // Messages come in record-time order although the file holds them topic by topic.
  bag.Select({"/odom", "/hesai/pandar", "/fix"});
  RosBagMessage message;
  std::int64_t last = 0;
  int count = 0;
  while (bag.Next(&message)) {
    EXPECT_GE(message.record_time_ns, last);
    last = message.record_time_ns;
    ++count;
  }
  EXPECT_EQ(count, 31 + 3 + 7);
  EXPECT_DOUBLE_EQ(bag.FractionRead(), 1.0);
}

TEST(Ros2BagTest, HesaiCloudsFromPythonReadWithTheirAbsoluteTimes) {
  std::unique_ptr<LidarReader> reader = OpenLidarReader(kPythonBag, BagOptions());
  LidarPoints batch;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(reader->ReadBatch(&batch)) << k;
    ASSERT_EQ(batch.size(), 32u);
    for (int i : {0, 13, 31}) {
      const LidarPoint& p = batch[static_cast<std::size_t>(i)];
      // float64 Unix seconds resolve 0.24 us.
      EXPECT_NEAR(p.time_gps_sow, kT0GpsSow + 0.1 * k + i / 320.0, 5e-7) << k << " " << i;
      EXPECT_FLOAT_EQ(p.point_in_lidar_m.x(), 5.0f + 0.5f * i);
      EXPECT_FLOAT_EQ(p.point_in_lidar_m.y(), 1.0f - k);
      EXPECT_FLOAT_EQ(p.point_in_lidar_m.z(), -0.75f);
      EXPECT_EQ(p.intensity, i);
      EXPECT_EQ(p.laser_id, i % 32);
    }
  }
  EXPECT_FALSE(reader->ReadBatch(&batch));
  EXPECT_EQ(reader->stats().data_packets, 3u);
  EXPECT_EQ(reader->stats().points, 96u);
}

TEST(Ros2BagTest, PythonPosesReadFromOdometryTfBigEndianAndNavSatFixWithImu) {
  RosPoseOptions options;
  options.format = "ros2-bag";
  std::string topic;
  EXPECT_THAT(ErrorOf([&] { ReadRosBagPoses(kPythonBag, options); }),
              AllOf(HasSubstr("python_sqlite_ros2"), HasSubstr("several trajectory topics"),
                    HasSubstr("trajectory.topic")));
  options.topic = "/odom";
  const std::vector<StampedPose> odom = ReadRosBagPoses(kPythonBag, options, &topic);
  EXPECT_EQ(topic, "/odom");
  options.topic.clear();
  options.parent_frame = "map";
  options.child_frame = "base_link";
  const std::vector<StampedPose> tf = ReadRosBagPoses(kPythonBag, options, &topic);
  EXPECT_EQ(topic, "/tf");
  ASSERT_EQ(odom.size(), 31u);
  ASSERT_EQ(tf.size(), 31u);
  const Eigen::Matrix3d yaw30 =
      Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (std::size_t j = 0; j < odom.size(); ++j) {
    const double t = -0.1 + 0.02 * j;
    EXPECT_NEAR(odom[j].time_gps_sow, kT0GpsSow + t, 1e-9);
    EXPECT_NEAR(odom[j].local_from_body.translation.x(), 2.0 * t, 1e-12);
    EXPECT_EQ(odom[j].local_from_body.translation.y(), 0.5);
    EXPECT_EQ(odom[j].local_from_body.translation.z(), 10.0);
    EXPECT_LT((odom[j].local_from_body.rotation - yaw30).norm(), 1e-12);
    EXPECT_EQ(odom[j].local_from_body.translation, tf[j].local_from_body.translation);
  }
  options.parent_frame = "base_link";
  options.child_frame = "lidar";
  EXPECT_EQ(ReadRosBagPoses(kPythonBag, options)[3].local_from_body.translation,
            Eigen::Vector3d(0.1, 0.0, -0.2));

  // Big-endian CDR.
  options = RosPoseOptions();
  options.format = "ros2-bag";
  options.max_gap_s = 1.0;
  options.topic = "/pose_be";
  const std::vector<StampedPose> be = ReadRosBagPoses(kPythonBag, options);
  ASSERT_EQ(be.size(), 3u);
  EXPECT_EQ(be[2].local_from_body.translation, Eigen::Vector3d(3.25, -2.5, 3.75));
  EXPECT_NEAR(be[2].time_gps_sow, kT0GpsSow + 0.4, 1e-9);

  // NavSatFix positions at the Imu's 100 Hz stamps, in the frame at (31, 121, 20).
  const LocalTangentFrame frame(Geodetic{DegToRad(31.0), DegToRad(121.0), 20.0});
  options.topic = "/fix";
  options.max_gap_s = 0.5;
  options.frame = &frame;
  const std::vector<StampedPose> fix = ReadRosBagPoses(kPythonBag, options, &topic);
  EXPECT_EQ(topic, "/fix + /imu");
  ASSERT_EQ(fix.size(), 61u);
  for (std::size_t j = 0; j < fix.size(); ++j) {
    const double t = -0.1 + 0.01 * j;
    EXPECT_NEAR(fix[j].time_gps_sow, kT0GpsSow + t, 1e-9) << j;
    EXPECT_NEAR(fix[j].local_from_body.translation.x(), 2.0 * t, 1e-6) << j;
    EXPECT_NEAR(fix[j].local_from_body.translation.y(), 0.0, 1e-6) << j;
    EXPECT_NEAR(fix[j].local_from_body.translation.z(), 0.0, 1e-6) << j;
    EXPECT_LT((fix[j].local_from_body.rotation - yaw30).norm(), 1e-6) << j;
  }
  options.frame = nullptr;
  EXPECT_THAT(ErrorOf([&] { ReadRosBagPoses(kPythonBag, options); }),
              AllOf(HasSubstr("topic /fix"), HasSubstr("local frame's origin")));
}

// A split bag: metadata.yaml lists two .db3 files, read one after the other as one bag.
TEST(Ros2BagTest, ASplitBagReadsAsOneBag) {
  for (int part = 0; part < 2; ++part) {
    Ros2BagWriter bag("split_part" + std::to_string(part));
    for (int j = 0; j < 50; ++j) {
      RosStampedPose p;
      const std::int64_t ns = kT0Ns + (part * 50 + j) * 10000000ll;
      p.header.stamp = RosTime::FromNanoseconds(ns);
      p.position = Eigen::Vector3d(0.01 * (part * 50 + j), 0, 0);
      bag.Write("/odom", ns, RosOdometryType().ros2_name,
                EncodeOdometry(p, RosWire::kCdrLittleEndian));
    }
  }
  fs::create_directories("split");
  for (int part = 0; part < 2; ++part) {
    const std::string name = "split_part" + std::to_string(part) + "_0.db3";
    fs::copy_file("split_part" + std::to_string(part) + "/" + name, "split/" + name,
                  fs::copy_options::overwrite_existing);
  }
  std::FILE* f = std::fopen("split/metadata.yaml", "w");
  std::fputs(
      "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
      "  relative_file_paths:\n    - split_part0_0.db3\n    - split_part1_0.db3\n",
      f);
  std::fclose(f);
  Ros2BagReader bag("split");
  ASSERT_EQ(bag.db3_files().size(), 2u);
  ASSERT_EQ(bag.topics().size(), 1u);
  EXPECT_EQ(bag.topics()[0].messages, 100u);
  EXPECT_NEAR(bag.topics()[0].last_time_unix_s - bag.topics()[0].first_time_unix_s, 0.99, 1e-6);
  RosPoseOptions options;
  options.format = "ros2-bag";
  const std::vector<StampedPose> poses = ReadRosBagPoses("split", options);
  ASSERT_EQ(poses.size(), 100u);
  for (std::size_t j = 0; j < poses.size(); ++j) {
    EXPECT_NEAR(poses[j].local_from_body.translation.x(), 0.01 * j, 1e-12) << j;
  }
}

// Fixes at 10 Hz (one without a fix), the Imu at 50 Hz, our writers, ROS 1 and ROS 2.
TEST(Ros2BagTest, NavSatFixAndImuMakeATrajectoryFromBothBagFormats) {
  const LocalTangentFrame frame(Geodetic{DegToRad(47.0), DegToRad(8.0), 400.0});
  const auto fixes_and_imu = [&](int skip_imu_from, int skip_imu_to, bool no_orientation) {
    std::vector<TestMessage> messages;
    for (int j = 0; j <= 20; ++j) {
      RosNavSatFix fix;
      fix.header.stamp = RosTime::FromNanoseconds(kT0Ns + j * 100000000ll);
      const Geodetic at = frame.GeodeticFromLocal(Eigen::Vector3d(3.0 * j * 0.1, -1.0, 5.0));
      fix.latitude_deg = RadToDeg(at.latitude_rad);
      fix.longitude_deg = RadToDeg(at.longitude_rad);
      fix.altitude_m = at.height_m;
      if (j == 7) {
        fix.status = -1;  // STATUS_NO_FIX: dropped
        fix.latitude_deg = 0.0;
      }
      messages.push_back({"/gnss/fix", fix.header.stamp.Nanoseconds(), &RosNavSatFixType(),
                          [fix](RosWire wire) { return EncodeNavSatFix(fix, wire); }});
    }
    for (int j = 0; j <= 100; ++j) {
      if (j >= skip_imu_from && j < skip_imu_to) continue;
      RosImu imu;
      imu.header.stamp = RosTime::FromNanoseconds(kT0Ns + j * 20000000ll);
      imu.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * j, Eigen::Vector3d::UnitX()));
      if (no_orientation && j == 50) imu.orientation_covariance[0] = -1.0;
      messages.push_back({"/imu/data", imu.header.stamp.Nanoseconds(), &RosImuType(),
                          [imu](RosWire wire) { return EncodeImu(imu, wire); }});
    }
    return messages;
  };
  for (const std::string& format : BagFormats()) {
    SCOPED_TRACE(format);
    const std::string path = format == "ros2-bag" ? "navsat_ros2" : "navsat.bag";
    WriteBag(format, path, fixes_and_imu(1000, 1000, false));
    RosPoseOptions options;
    options.format = format;
    options.frame = &frame;
    std::string topic;
    const std::vector<StampedPose> poses = ReadRosBagPoses(path, options, &topic);
    EXPECT_EQ(topic, "/gnss/fix + /imu/data");  // the only NavSatFix and Imu topics
    ASSERT_EQ(poses.size(), 101u);
    for (std::size_t j = 0; j < poses.size(); ++j) {
      const double t = 0.02 * j;
      EXPECT_NEAR(poses[j].time_gps_sow, kT0GpsSow + t, 1e-9);
      // Linear motion: the interpolation (also across the dropped fix) is exact.
      EXPECT_LT((poses[j].local_from_body.translation - Eigen::Vector3d(3.0 * t, -1.0, 5.0)).norm(),
                1e-6)
          << j;
      // The Imu's ENU at the body is the local frame turned by the longitude and latitude
      // differences: at 47 deg, 2.2948e-7 rad per m east (1 / ((N + h) cos(lat))) and
      // 1.5700e-7 rad per m north (1 / (M + h)).
      const Eigen::Matrix3d imu =
          Eigen::AngleAxisd(0.01 * j, Eigen::Vector3d::UnitX()).toRotationMatrix();
      EXPECT_NEAR(RotationAngleBetween(poses[j].local_from_body.rotation, imu),
                  std::hypot(2.2948e-7 * 3.0 * t, 1.5700e-7 * 1.0), 1e-9)
          << j;
    }
    // An Imu gap of 0.6 s; an Imu that gives no orientation; no origin.
    WriteBag(format, path, fixes_and_imu(40, 70, false));
    EXPECT_THAT(ErrorOf([&] { ReadRosBagPoses(path, options); }),
                AllOf(HasSubstr(path), HasSubstr("topic /imu/data"),
                      HasSubstr("1 gaps longer than 0.500 s between orientations"),
                      HasSubstr("the longest 0.620 s")));
    options.max_gap_s = 0.15;  // the fixes' 0.2 s hole at the dropped one
    WriteBag(format, path, fixes_and_imu(1000, 1000, false));
    EXPECT_THAT(ErrorOf([&] { ReadRosBagPoses(path, options); }),
                AllOf(HasSubstr("topic /gnss/fix"), HasSubstr("between fixes")));
    options.max_gap_s = 0.5;
    WriteBag(format, path, fixes_and_imu(1000, 1000, true));
    EXPECT_THAT(ErrorOf([&] { ReadRosBagPoses(path, options); }),
                AllOf(HasSubstr(path), HasSubstr("topic /imu/data"), HasSubstr("message 51"),
                      HasSubstr("no orientation")));
  }
}

// Real Velodyne captures written by our writer into a ROS 2 bag as VelodyneScan messages (each
// packet stamped with its pcap record time) read back as the pcap reader reads the capture.
TEST(Ros2BagTest, RealVelodyneCapturesReadBackIdenticallyFromARos2Bag) {
  const std::string real = BORESIGHT_REAL_DATA_DIR;
  struct Case {
    std::string pcap, model;
  };
  for (const Case& c : {Case{real + "/mrpt-velodyne/sample_velodyne_vlp16_gps.pcap", "VLP-16"},
                        Case{real + "/mrpt-velodyne/sample_velodyne_hdl32.pcap", "HDL-32E"},
                        Case{real + "/rust-lidar-utils/velodyne_vlp32.pcap", "VLP-32C"}}) {
    const std::string bag_path = "real_" + c.model + "_ros2";
    const std::uint64_t packets = WriteCaptureAsVelodyneScans("ros2-bag", c.pcap, bag_path);
    EXPECT_TRUE(fs::exists(fs::path(bag_path) / "metadata.yaml"));
    ExpectBagReadsAsTheCapture("ros2-bag", c.pcap, c.model, bag_path, packets);
  }
}

}  // namespace
}  // namespace boresight

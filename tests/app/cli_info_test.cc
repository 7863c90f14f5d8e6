// `boresight info FILE`: a ROS 1 or ROS 2 bag's topics, types, counts and time spans; a PCD sweep
// folder's fields and time span; a clear error for anything else.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "tests/app/cli_run.h"

namespace {

using boresight::testing::CliRun;
using boresight::testing::RunCli;

using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(CliInfoTest, ListsABagsTopics) {
  const CliRun info = RunCli("info " + std::string(BORESIGHT_SOURCE_DIR) +
                             "/tests/data/ros/python_rosbag_ouster.bag");
  if (info.output.find("no ROS 1 bag support") != std::string::npos) {
    GTEST_SKIP() << "built without librosbag";
  }
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_THAT(info.output,
              AllOf(HasSubstr("3 topics, 65 messages"), HasSubstr("/odom"),
                    HasSubstr("nav_msgs/Odometry"), HasSubstr("/os_cloud_node/points"),
                    HasSubstr("sensor_msgs/PointCloud2"), HasSubstr("1750000000.200000")));
}

TEST(CliInfoTest, ListsARos2BagsTopicsAndReadsItsLidar) {
  const std::string bag = std::string(BORESIGHT_SOURCE_DIR) + "/tests/data/ros/python_sqlite_ros2";
  const CliRun info = RunCli("info " + bag);
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_THAT(info.output, AllOf(HasSubstr("ROS 2 bag"), HasSubstr("6 topics, 136 messages"),
                                 HasSubstr("sensor_msgs/msg/NavSatFix"), HasSubstr("/hesai/pandar"),
                                 HasSubstr("1750000000.200000")));
  const CliRun read = RunCli("info --read " + bag + "/python_sqlite_ros2_0.db3");
  EXPECT_EQ(read.exit_code, 0) << read.output;
  EXPECT_THAT(read.output, AllOf(HasSubstr("3 messages of /hesai/pandar"), HasSubstr("96 points"),
                                 HasSubstr("points/s")));
  const CliRun wrong = RunCli("info --read --topic /odom " + bag);
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_THAT(wrong.output, AllOf(HasSubstr("python_sqlite_ros2"),
                                  HasSubstr("topic /odom is nav_msgs/msg/Odometry, not a LiDAR")));
}

TEST(CliInfoTest, DescribesPcdSweepsAndRefusesOtherFiles) {
  const CliRun sweeps =
      RunCli("info " + std::string(BORESIGHT_REAL_DATA_DIR) + "/pjlab-lidar2imu/top_center_lidar");
  EXPECT_EQ(sweeps.exit_code, 0) << sweeps.output;
  EXPECT_THAT(sweeps.output,
              AllOf(HasSubstr("binary_compressed, 80787 points"), HasSubstr("timestamp:float64"),
                    HasSubstr("2 sweeps, 161540 points")));
  const CliRun other = RunCli("info " + std::string(BORESIGHT_SOURCE_DIR) + "/README.md");
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_THAT(other.output, AllOf(HasSubstr("README.md"), HasSubstr("neither a ROS 1 bag")));
}

}  // namespace

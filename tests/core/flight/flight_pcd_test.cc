// LoadFlight on real robotics data: the PJLab lidar2imu PCD sweeps (binary_compressed,
// absolute per-point Unix times) with the NovAtel poses (3x4 matrices named by clock time,
// UTC+8) through a manifest, against the known answers of its SOURCE.txt.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "core/flight/flight.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kPjlab = std::string(BORESIGHT_REAL_DATA_DIR) + "/pjlab-lidar2imu";
// 2021-10-26 08:21:29.468 UTC (the first pose's name, 16:21:29.468 at UTC+8) in GPS seconds of
// week: Tuesday (2 days after the GPS week's start) + 18 leap seconds.
constexpr double kFirstPoseGpsSow = 2 * 86400.0 + 8 * 3600.0 + 21 * 60.0 + 29.468 + 18.0;

std::string WriteManifest(const std::string& folder, const std::string& lidar_extra = "",
                          const std::string& trajectory_extra = "") {
  fs::create_directories(folder);
  const std::string path = folder + "/flight.yaml";
  std::ofstream(path) << "boresight_flight: 1\n"
                         "name: pjlab lidar2imu\n"
                         "lidar:\n"
                         "  path: "
                      << kPjlab << "/top_center_lidar\n"
                      << "  format: pcd-sweeps\n"
                      << lidar_extra
                      << "trajectory:\n"
                         "  path: "
                      << kPjlab << "/NovAtel-pose-lidar-time.txt\n"
                      << "  format: pose-3x4-text\n"
                         "  origin: {latitude_deg: 31.0, longitude_deg: 121.5, height_m: 10}\n"
                         "  utc_offset_h: 8\n"
                      << trajectory_extra
                      << "time: {leap_seconds: 18}\n"
                         // The upstream tool's initial GNSS -> LiDAR guess (SOURCE.txt):
                         // R = Rz(-90 deg), t = (-1, 0, -1.3).
                         "initial_body_from_lidar: {roll_deg: 0, pitch_deg: 0, yaw_deg: -90, "
                         "x_m: -1, y_m: 0, z_m: -1.3}\n";
  return path;
}

TEST(FlightPcdTest, RealPjlabSweepsAndNovatelPosesLoadAsAFlight) {
  const std::string manifest_path = WriteManifest(fs::absolute("pjlab_case").string());
  const FlightManifest manifest = LoadFlightManifest(manifest_path);
  EXPECT_EQ(manifest.lidar.format, "pcd-sweeps");
  EXPECT_NEAR(manifest.initial_body_from_lidar.yaw_deg, -90.0, 0.0);

  // The reader alone: the first sweep is SOURCE.txt's known answer (80787 points, Unix times
  // 1635236489.369082 .. 1635236489.468977, rings 0..60).
  LoadFlightOptions options;
  options.min_range_m = 0.0;
  options.max_range_m = 1.0e6;
  std::unique_ptr<LidarReader> reader =
      OpenLidarReader(manifest.lidar.path, LidarReaderOptionsFor(manifest, options));
  LidarPoints sweep;
  ASSERT_TRUE(reader->ReadBatch(&sweep));
  ASSERT_EQ(sweep.size(), 80787u);
  const double unix_to_sow = kFirstPoseGpsSow - 1635236489.468;  // same instant, both bases
  EXPECT_NEAR(sweep.front().time_gps_sow, 1635236489.369082 + unix_to_sow, 2e-6);
  EXPECT_NEAR(sweep.back().time_gps_sow, 1635236489.468977 + unix_to_sow, 2e-6);
  EXPECT_TRUE(std::is_sorted(
      sweep.begin(), sweep.end(),
      [](const LidarPoint& a, const LidarPoint& b) { return a.time_gps_sow < b.time_gps_sow; }));
  int max_ring = 0;
  std::uint64_t first_sweep_before_trajectory = 0;
  for (const LidarPoint& p : sweep) {
    max_ring = std::max<int>(max_ring, p.laser_id);
    if (p.time_gps_sow < kFirstPoseGpsSow - 1e-7) ++first_sweep_before_trajectory;
  }
  EXPECT_EQ(max_ring, 60);
  // The sweep ends at its file name's time, the first pose's: nearly all of it is earlier.
  EXPECT_GT(first_sweep_before_trajectory, 80787u * 98 / 100);
  LidarPoints second;
  ASSERT_TRUE(reader->ReadBatch(&second));
  EXPECT_GT(second.size(), 80000u);
  EXPECT_FALSE(reader->ReadBatch(&sweep));

  // The flight.
  CancelFlag progress;
  const Flight flight = LoadFlight(manifest_path, options, &progress);
  const Trajectory& trajectory = flight.trajectory;
  EXPECT_EQ(trajectory.size(), 1081u);  // SOURCE.txt: 1081 poses at 10 Hz over 108 s
  EXPECT_NEAR(trajectory.start_time(), kFirstPoseGpsSow, 1e-6);
  EXPECT_NEAR(trajectory.duration_s(), 108.061, 1e-6);  // 16:21:29.468 .. 16:23:17.529
  EXPECT_TRUE(trajectory.gaps().empty());
  double path_m = 0.0;
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    path_m += (trajectory.position_in_local_m(i) - trajectory.position_in_local_m(i - 1)).norm();
  }
  EXPECT_NEAR(path_m, 252.0, 8.0);  // SOURCE.txt: the vehicle drives ~252 m
  // The first pose is (nearly) the identity: the file's poses are relative to the first.
  EXPECT_LT(trajectory.position_in_local_m(0).norm(), 1e-3);

  EXPECT_EQ(flight.stats.points_read, 80787u + second.size());
  EXPECT_EQ(flight.stats.points_before_trajectory, first_sweep_before_trajectory);
  EXPECT_EQ(flight.stats.points_after_trajectory, 0u);
  EXPECT_EQ(flight.points.size(), flight.stats.points_read - first_sweep_before_trajectory);
  EXPECT_EQ(flight.stats.lidar.data_packets, 2u);  // sweeps
  std::set<double> times;
  for (const LidarPoint& p : flight.points) {
    ASSERT_GE(p.time_gps_sow, trajectory.start_time());
    ASSERT_LE(p.time_gps_sow, trajectory.end_time());
    times.insert(p.time_gps_sow);
  }
  EXPECT_TRUE(std::is_sorted(
      flight.points.begin(), flight.points.end(),
      [](const LidarPoint& a, const LidarPoint& b) { return a.time_gps_sow < b.time_gps_sow; }));
  // Points carry their own firing times (this unit stamps its beams in groups: about 300
  // distinct times in the 0.1 s of the second sweep), spanning that sweep.
  EXPECT_GT(times.size(), 250u);
  EXPECT_NEAR(flight.points.back().time_gps_sow - flight.points.front().time_gps_sow, 0.1, 0.005);
  // Each point is posed at its own time: the poses at the first and last kept point differ by
  // the vehicle's (tiny) motion, exactly as the trajectory interpolates it.
  const Rigid3d first = trajectory.LocalFromBodyAt(flight.points.front().time_gps_sow);
  const Rigid3d last = trajectory.LocalFromBodyAt(flight.points.back().time_gps_sow);
  const double moved_m = (last.translation - first.translation).norm();
  EXPECT_GT(moved_m, 1e-5);
  EXPECT_LT(moved_m, 3e-4);  // SOURCE.txt: < 0.3 mm in the first 0.5 s
  EXPECT_THAT(flight.stats.lidar.BriefReport(), HasSubstr("2 sweeps"));
}

TEST(FlightPcdTest, WrongTimeSystemIsAClearError) {
  const std::string manifest_path =
      WriteManifest(fs::absolute("pjlab_gps_sow").string(), "  time_system: gps-sow\n");
  try {
    LoadFlight(manifest_path, LoadFlightOptions());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()),
                AllOf(HasSubstr("2021-10-26-16-21-29-468.pcd"),
                      HasSubstr("not a GPS second of week"), HasSubstr("lidar.time_system: unix")));
  }
}

TEST(FlightPcdTest, ANamedTimeFieldThatIsMissingIsAClearError) {
  const std::string manifest_path =
      WriteManifest(fs::absolute("pjlab_no_field").string(), "  time_field: t\n");
  try {
    LoadFlight(manifest_path, LoadFlightOptions());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), AllOf(HasSubstr(".pcd"), HasSubstr("no field 't'"),
                                             HasSubstr("timestamp:float64")));
  }
}

TEST(FlightPcdTest, PoseFilesNeedAnOrigin) {
  const std::string folder = fs::absolute("pjlab_no_origin").string();
  fs::create_directories(folder);
  const std::string path = folder + "/flight.yaml";
  std::ofstream(path) << "boresight_flight: 1\nlidar: {path: " << kPjlab
                      << "/top_center_lidar, format: pcd-sweeps}\ntrajectory: {path: " << kPjlab
                      << "/NovAtel-pose-lidar-time.txt, format: pose-3x4-text}\n";
  try {
    LoadFlightManifest(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(
        std::string(e.what()),
        AllOf(HasSubstr("flight.yaml"), HasSubstr("trajectory.origin"), HasSubstr("is missing")));
  }
}

TEST(FlightPcdTest, TheNewManifestKeysRoundTripAndAreChecked) {
  const std::string folder = fs::absolute("new_keys").string();
  fs::create_directories(folder);
  std::ofstream(folder + "/flight.bag") << "stand-in";
  FlightManifest m;
  m.manifest_path = folder + "/flight.yaml";
  m.lidar.path = folder + "/flight.bag";
  m.lidar.format = "ros1-bag";
  m.lidar.topic = "/points";
  m.lidar.time_field = "t";
  m.lidar.time_system = "gps-sow";
  m.trajectory.path = folder + "/flight.bag";
  m.trajectory.format = "ros1-bag";
  m.trajectory.topic = "/tf";
  m.trajectory.parent_frame = "map";
  m.trajectory.child_frame = "base_link";
  m.trajectory.has_origin = true;
  m.trajectory.origin_latitude_deg = 41.1785;
  m.trajectory.origin_longitude_deg = -8.6068;
  m.trajectory.origin_height_m = 150.25;
  m.trajectory.time_system = "unix";
  m.trajectory.utc_offset_h = 1.0;
  SaveFlightManifest(m, m.manifest_path);
  const FlightManifest back = LoadFlightManifest(m.manifest_path);
  EXPECT_EQ(back.lidar.topic, "/points");
  EXPECT_EQ(back.lidar.time_field, "t");
  EXPECT_EQ(back.lidar.time_system, "gps-sow");
  EXPECT_EQ(back.trajectory.topic, "/tf");
  EXPECT_EQ(back.trajectory.parent_frame, "map");
  EXPECT_EQ(back.trajectory.child_frame, "base_link");
  EXPECT_TRUE(back.trajectory.has_origin);
  EXPECT_EQ(back.trajectory.origin_latitude_deg, 41.1785);
  EXPECT_EQ(back.trajectory.origin_longitude_deg, -8.6068);
  EXPECT_EQ(back.trajectory.origin_height_m, 150.25);
  EXPECT_EQ(back.trajectory.utc_offset_h, 1.0);
  EXPECT_EQ(back.trajectory.leap_seconds, back.leap_seconds);

  auto error_of = [&](const std::string& text) -> std::string {
    std::ofstream(folder + "/bad.yaml") << text;
    try {
      LoadFlightManifest(folder + "/bad.yaml");
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string lidar = "boresight_flight: 1\nlidar: {path: flight.bag, format: ros1-bag";
  EXPECT_THAT(
      error_of(lidar + ", time_system: tai}\ntrajectory: {path: flight.bag, format: sbet}\n"),
      AllOf(HasSubstr("lidar.time_system"), HasSubstr("'tai' is not one of: unix, gps-sow")));
  EXPECT_THAT(error_of(lidar + "}\ntrajectory: {path: flight.bag, format: sbet, origin: "
                               "{latitude_deg: 1, longitude_deg: 2, height_m: 3}}\n"),
              AllOf(HasSubstr("trajectory.origin"), HasSubstr("only for pose files and bags")));
  EXPECT_THAT(error_of(lidar + "}\ntrajectory: {path: flight.bag, format: pose-text, origin: "
                               "{latitude_deg: 91, longitude_deg: 2, height_m: 3}}\n"),
              HasSubstr("trajectory.origin.latitude_deg"));
  EXPECT_THAT(error_of(lidar + "}\ntrajectory: {path: flight.bag, format: pose-text, origin: "
                               "{latitude_deg: 1, height_m: 3}}\n"),
              AllOf(HasSubstr("trajectory.origin.longitude_deg"), HasSubstr("is missing")));
  EXPECT_THAT(error_of("boresight_flight: 1\nlidar: {path: missing_folder, format: pcd-sweeps}\n"
                       "trajectory: {path: flight.bag, format: sbet}\n"),
              AllOf(HasSubstr("lidar.path"), HasSubstr("file or folder 'missing_folder'")));
}

// ROS 2 bags are folders (or a .db3 file); a NavSatFix trajectory names its Imu topic.
TEST(FlightPcdTest, Ros2BagFoldersAndTheOrientationTopicRoundTrip) {
  const std::string folder = fs::absolute("ros2_keys").string();
  fs::create_directories(folder + "/flight_bag");
  FlightManifest m;
  m.manifest_path = folder + "/flight.yaml";
  m.lidar.path = m.trajectory.path = folder + "/flight_bag";
  m.lidar.format = m.trajectory.format = "ros2-bag";
  m.lidar.topic = "/points";
  m.trajectory.topic = "/gnss/fix";
  m.trajectory.orientation_topic = "/imu/data";
  m.trajectory.has_origin = true;
  SaveFlightManifest(m, m.manifest_path);
  const FlightManifest back = LoadFlightManifest(m.manifest_path);
  EXPECT_EQ(back.lidar.format, "ros2-bag");
  EXPECT_EQ(back.lidar.path, folder + "/flight_bag");
  EXPECT_EQ(back.trajectory.format, "ros2-bag");
  EXPECT_EQ(back.trajectory.topic, "/gnss/fix");
  EXPECT_EQ(back.trajectory.orientation_topic, "/imu/data");
  // A folder is no ROS 1 bag.
  std::ofstream(folder + "/bad.yaml")
      << "boresight_flight: 1\nlidar: {path: flight_bag, format: ros1-bag}\n"
         "trajectory: {path: flight_bag, format: ros2-bag}\n";
  try {
    LoadFlightManifest(folder + "/bad.yaml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("lidar.path"), HasSubstr("flight_bag")));
  }
}

// A NavSatFix + Imu trajectory (the Python-assembled ROS 2 bag of tests/data/ros/) through
// LoadTrajectory: positions in the manifest's frame, motion from the pose differences.
TEST(FlightPcdTest, NavSatFixAndImuFromARos2BagLoadAsATrajectory) {
  TrajectorySource source;
  source.path = std::string(BORESIGHT_SOURCE_DIR) + "/tests/data/ros/python_sqlite_ros2";
  source.format = "ros2-bag";
  source.topic = "/fix";
  source.orientation_topic = "/imu";
  source.has_origin = true;
  source.origin_latitude_deg = 31.0;
  source.origin_longitude_deg = 121.0;
  source.origin_height_m = 20.0;
  const Trajectory trajectory = LoadTrajectory(source);
  ASSERT_EQ(trajectory.size(), 61u);           // the Imu's 100 Hz stamps within the fixes' 0.6 s
  const double t0 = trajectory.time(0) + 0.1;  // 1750000000 Unix s
  const Rigid3d pose = trajectory.LocalFromBodyAt(t0 + 0.25);
  EXPECT_NEAR(pose.translation.x(), 0.5, 1e-6);  // 2 m/s east
  EXPECT_NEAR(pose.translation.y(), 0.0, 1e-6);
  EXPECT_NEAR(pose.translation.z(), 0.0, 1e-6);
  EXPECT_NEAR(trajectory.MotionAt(t0 + 0.25).velocity_local_mps.x(), 2.0, 1e-4);
  EXPECT_THAT(trajectory.BriefReport(), HasSubstr("/fix + /imu"));
  source.orientation_topic = "/odom";
  try {
    LoadTrajectory(source);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("python_sqlite_ros2"),
                                HasSubstr("topic /odom is nav_msgs/msg/Odometry, not a trajectory "
                                          "orientation (sensor_msgs/Imu)")));
  }
}

}  // namespace
}  // namespace boresight

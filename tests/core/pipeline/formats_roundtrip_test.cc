// Round trips through the robotics formats: a simulated flight (pcap + SBET) rewritten as PCD
// sweeps + pose text loads as the same flight (same points, times within float64's Unix-time
// resolution, same coordinates, same poses) and calibrates to the same answer; likewise as
// ROS 1 and ROS 2 bags.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>

#include "core/flight/flight.h"
#include "core/lidar/ros_bag.h"
#include "core/pipeline/pipeline.h"
#include "core/sim/flight_export.h"
#include "core/sim/simulator.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

// Unix seconds (~1.78e9) in float64 resolve 0.24 us; the export rounds once.
constexpr double kUnixTimeToleranceS = 2.5e-7;

struct SimulatedFlight {
  std::string manifest;
  SimulationTruth truth;
};

SimulatedFlight Simulate(const std::string& scenario, std::uint64_t seed, double scale) {
  SimulationOptions options = ScenarioOptions(scenario);
  options.seed = seed;
  options.scale = scale;
  const std::string dir = "roundtrip-" + scenario + "-" + std::to_string(seed);
  SimulatedFlight flight;
  flight.manifest = SimulateFlight(options, dir).manifest_path;
  flight.truth = ReadSimulationTruth((fs::path(dir) / "truth.yaml").string());
  return flight;
}

void ExpectSameFlight(const Flight& a, const Flight& b, double time_tolerance_s) {
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(a.stats.points_read, b.stats.points_read);
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    ASSERT_NEAR(a.points[i].time_gps_sow, b.points[i].time_gps_sow, time_tolerance_s) << i;
    ASSERT_EQ(a.points[i].point_in_lidar_m, b.points[i].point_in_lidar_m) << i;
    ASSERT_EQ(a.points[i].intensity, b.points[i].intensity) << i;
    ASSERT_EQ(a.points[i].laser_id, b.points[i].laser_id) << i;
  }
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  EXPECT_NEAR(a.trajectory.frame().origin().latitude_rad,
              b.trajectory.frame().origin().latitude_rad, 1e-15);
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    ASSERT_NEAR(a.trajectory.time(i), b.trajectory.time(i), std::max(time_tolerance_s, 1e-9)) << i;
    ASSERT_LT((a.trajectory.position_in_local_m(i) - b.trajectory.position_in_local_m(i)).norm(),
              1e-7)
        << i;
    ASSERT_LT(RotationAngleBetween(a.trajectory.local_from_body(i).rotation,
                                   b.trajectory.local_from_body(i).rotation),
              1e-11)
        << i;
  }
}

void ExpectSameCalibration(const CalibrationResult& a, const CalibrationResult& b,
                           double max_sigmas) {
  ASSERT_TRUE(a.usable) << a.message;
  ASSERT_TRUE(b.usable) << b.message;
  const auto sigma = a.solve.Sigma();
  for (int i = 0; i < 6; ++i) {
    std::cout << Extrinsics::ParameterName(i) << ": " << a.estimate[i] << " vs " << b.estimate[i]
              << " (" << std::abs(a.estimate[i] - b.estimate[i]) / sigma[i] << " sigma)\n";
    EXPECT_LE(std::abs(a.estimate[i] - b.estimate[i]), max_sigmas * sigma[i])
        << Extrinsics::ParameterName(i);
  }
}

TEST(FormatsRoundTrip, PcdSweepsAndPoseTextLoadAndCalibrateAsThePcapFlight) {
  const SimulatedFlight sim = Simulate("thesis", 5, 0.3);
  FlightExportOptions export_options;
  export_options.gps_week = sim.truth.gps_week;
  export_options.time_system = TimeSystem::kUnix;  // as drivers write them
  const FlightExportSummary exported =
      ExportFlightAsPcdSweeps(sim.manifest, "roundtrip-thesis-5-pcd", export_options);
  const Flight pcap = LoadFlight(sim.manifest, LoadFlightOptions());
  const Flight pcd = LoadFlight(exported.manifest_path, LoadFlightOptions());
  EXPECT_EQ(pcd.manifest.lidar.format, "pcd-sweeps");
  EXPECT_EQ(pcd.manifest.trajectory.format, "pose-text");
  EXPECT_EQ(exported.points, pcap.stats.points_read);  // the sim's points are all in range
  EXPECT_GT(exported.sweeps, 10u);
  EXPECT_EQ(pcd.stats.lidar.data_packets, exported.sweeps);
  ExpectSameFlight(pcap, pcd, kUnixTimeToleranceS);

  // Written with GPS seconds of week (exact), the sweeps with the original SBET are the same
  // flight to the bit and calibrate to the same answer. (With Unix times the 0.24 us rounding
  // alone moved this short flight's answer by up to 0.9 sigma: the solver's point sample is
  // not continuous in the points' times.)
  export_options.time_system = TimeSystem::kGpsSow;
  const FlightExportSummary exact =
      ExportFlightAsPcdSweeps(sim.manifest, "roundtrip-thesis-5-pcd-sow", export_options);
  FlightManifest sweeps_and_sbet = LoadFlightManifest(exact.manifest_path);
  sweeps_and_sbet.trajectory = pcap.manifest.trajectory;
  SaveFlightManifest(sweeps_and_sbet, "roundtrip-thesis-5-pcd-sow/flight-sbet.yaml");
  const Flight pcd_sbet =
      LoadFlight("roundtrip-thesis-5-pcd-sow/flight-sbet.yaml", LoadFlightOptions());
  ExpectSameFlight(pcap, pcd_sbet, 0.0);
  const CalibrationResult from_pcap = RunCalibration(pcap, PipelineOptions());
  ExpectSameCalibration(from_pcap, RunCalibration(pcd_sbet, PipelineOptions()), 1e-9);

  // The pose text carries no velocities: they come from pose differences (the SBET's were the
  // simulator's true motion), which moves the flight lines' ends and the time-offset solve's
  // motion a little. Measured: up to 0.64 sigma (y) on this short flight.
  const Flight pcd_poses = LoadFlight(exact.manifest_path, LoadFlightOptions());
  ExpectSameFlight(pcap, pcd_poses, 1e-9);
  ExpectSameCalibration(from_pcap, RunCalibration(pcd_poses, PipelineOptions()), 2.0);
}

TEST(FormatsRoundTrip, RosBagsLoadAsThePcapFlight) {
  if (!RosBagSupported()) GTEST_SKIP() << "built without librosbag";
  const SimulatedFlight sim = Simulate("thesis", 5, 0.3);
  const Flight pcap = LoadFlight(sim.manifest, LoadFlightOptions());
  RosBagExportOptions options;
  options.gps_week = sim.truth.gps_week;

  // VelodyneScan + Odometry: the raw packets go through the same decoder, the ROS stamps give
  // the same hour: the points are the pcap's to the bit.
  options.velodyne_scan = true;
  const FlightExportSummary scan =
      ExportFlightAsRosBag(sim.manifest, "roundtrip-bag-scan", options);
  const Flight from_scan = LoadFlight(scan.manifest_path, LoadFlightOptions());
  EXPECT_EQ(from_scan.manifest.lidar.topic, "/velodyne_packets");
  EXPECT_EQ(from_scan.stats.lidar.sensor_model, "VLP-16");
  EXPECT_EQ(from_scan.stats.lidar.data_packets, scan.sweeps);
  ExpectSameFlight(pcap, from_scan, 0.0);

  // PointCloud2 (Velodyne's float32 time after the header stamp) + TF: times to float32's
  // resolution of 0.1 s (7.5 ns).
  options.velodyne_scan = false;
  options.tf = true;
  const FlightExportSummary cloud =
      ExportFlightAsRosBag(sim.manifest, "roundtrip-bag-cloud", options);
  const Flight from_cloud = LoadFlight(cloud.manifest_path, LoadFlightOptions());
  EXPECT_EQ(from_cloud.manifest.trajectory.topic, "/tf");
  EXPECT_EQ(cloud.points, pcap.stats.points_read);
  ExpectSameFlight(pcap, from_cloud, 2e-8);

  // Bad inputs name the file, the topic and the problem.
  auto error_of = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  FlightManifest wrong_topic = from_cloud.manifest;
  wrong_topic.lidar.topic = "/velodyne_points";
  EXPECT_THAT(error_of([&] {
                OpenLidarReader(wrong_topic.lidar.path,
                                LidarReaderOptionsFor(wrong_topic, LoadFlightOptions()));
              }),
              AllOf(HasSubstr("flight.bag"), HasSubstr("no topic /velodyne_points"),
                    HasSubstr("/points (sensor_msgs/PointCloud2)")));
  FlightManifest wrong_type = from_cloud.manifest;
  wrong_type.lidar.topic = "/tf";
  EXPECT_THAT(error_of([&] {
                OpenLidarReader(wrong_type.lidar.path,
                                LidarReaderOptionsFor(wrong_type, LoadFlightOptions()));
              }),
              AllOf(HasSubstr("topic /tf is tf2_msgs/TFMessage, not a LiDAR")));
  TrajectorySource wrong_frames = from_cloud.manifest.trajectory;
  wrong_frames.child_frame = "imu";
  EXPECT_THAT(error_of([&] { LoadTrajectory(wrong_frames); }),
              AllOf(HasSubstr("flight.bag"), HasSubstr("topic /tf"),
                    HasSubstr("no transform map -> imu"), HasSubstr("map -> base_link")));
  // A trajectory with gaps: the pose stream thinned beyond max_trajectory_gap_s.
  TrajectoryOptions strict;
  strict.max_gap_s = 0.002;  // the SBET's 200 Hz records are 5 ms apart
  EXPECT_THAT(error_of([&] { LoadTrajectory(from_cloud.manifest.trajectory, strict); }),
              AllOf(HasSubstr("topic /tf"), HasSubstr("gaps longer than 0.002 s")));
  // A truncated bag.
  const std::string bytes = ReadWholeFile(cloud.lidar_path);
  WriteFileAtomically("roundtrip-bag-cloud/cut.bag", bytes.substr(0, bytes.size() / 2));
  LidarReaderOptions reader_options =
      LidarReaderOptionsFor(from_cloud.manifest, LoadFlightOptions());
  EXPECT_THAT(error_of([&] {
                auto reader = OpenLidarReader("roundtrip-bag-cloud/cut.bag", reader_options);
                LidarPoints batch;
                while (reader->ReadBatch(&batch)) {
                }
              }),
              HasSubstr("cut.bag"));
}

// The same flight as a ROS 2 bag (CDR in SQLite): the points and poses are the ROS 1 bag's.
TEST(FormatsRoundTrip, Ros2BagsLoadAndCalibrateAsThePcapFlight) {
  const SimulatedFlight sim = Simulate("thesis", 5, 0.3);
  const Flight pcap = LoadFlight(sim.manifest, LoadFlightOptions());
  RosBagExportOptions options;
  options.gps_week = sim.truth.gps_week;
  options.ros2 = true;

  // VelodyneScan + Odometry: the points are the pcap's to the bit.
  options.velodyne_scan = true;
  const FlightExportSummary scan =
      ExportFlightAsRosBag(sim.manifest, "roundtrip-ros2-scan", options);
  EXPECT_TRUE(fs::is_regular_file(fs::path(scan.lidar_path) / "metadata.yaml"));
  const Flight from_scan = LoadFlight(scan.manifest_path, LoadFlightOptions());
  EXPECT_EQ(from_scan.manifest.lidar.format, "ros2-bag");
  EXPECT_EQ(from_scan.manifest.trajectory.format, "ros2-bag");
  EXPECT_EQ(from_scan.manifest.lidar.topic, "/velodyne_packets");
  EXPECT_EQ(from_scan.stats.lidar.sensor_model, "VLP-16");
  EXPECT_EQ(from_scan.stats.lidar.data_packets, scan.sweeps);
  ExpectSameFlight(pcap, from_scan, 0.0);

  // PointCloud2 + TF: times to float32's resolution of the time after the header stamp.
  options.velodyne_scan = false;
  options.tf = true;
  const FlightExportSummary cloud =
      ExportFlightAsRosBag(sim.manifest, "roundtrip-ros2-cloud", options);
  const Flight from_cloud = LoadFlight(cloud.manifest_path, LoadFlightOptions());
  EXPECT_EQ(from_cloud.manifest.trajectory.topic, "/tf");
  EXPECT_EQ(cloud.points, pcap.stats.points_read);
  ExpectSameFlight(pcap, from_cloud, 2e-8);

  // The poses carry no velocities (as with pose text): within 2 sigma of the pcap's answer.
  ExpectSameCalibration(RunCalibration(pcap, PipelineOptions()),
                        RunCalibration(from_scan, PipelineOptions()), 2.0);

  // A trajectory with gaps, a truncated .db3: errors naming the file and topic.
  auto error_of = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  TrajectoryOptions strict;
  strict.max_gap_s = 0.002;  // the SBET's 200 Hz records are 5 ms apart
  EXPECT_THAT(error_of([&] { LoadTrajectory(from_cloud.manifest.trajectory, strict); }),
              AllOf(HasSubstr("flight_bag"), HasSubstr("topic /tf"),
                    HasSubstr("gaps longer than 0.002 s")));
  const std::string db3 = (fs::path(cloud.lidar_path) / "flight_bag_0.db3").string();
  const std::string bytes = ReadWholeFile(db3);
  WriteFileAtomically("roundtrip-ros2-cloud/cut.db3", bytes.substr(0, bytes.size() / 2));
  LidarReaderOptions reader_options =
      LidarReaderOptionsFor(from_cloud.manifest, LoadFlightOptions());
  EXPECT_THAT(error_of([&] {
                auto reader = OpenLidarReader("roundtrip-ros2-cloud/cut.db3", reader_options);
                LidarPoints batch;
                while (reader->ReadBatch(&batch)) {
                }
              }),
              AllOf(HasSubstr("cut.db3"), HasSubstr("truncated ROS 2 bag")));
}

TEST(FormatsRoundTrip, ExportRefusesItsSourceFolder) {
  const SimulatedFlight sim = Simulate("thesis", 6, 0.05);
  FlightExportOptions options;
  options.gps_week = sim.truth.gps_week;
  try {
    ExportFlightAsPcdSweeps(sim.manifest, fs::path(sim.manifest).parent_path().string(), options);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("must not be the source flight's folder"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace boresight

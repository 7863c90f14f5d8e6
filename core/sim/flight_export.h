#pragma once
// A flight (usually a simulated one) rewritten in the robotics formats, for round trips and for
// trying boresight's readers: the LiDAR points exactly as the manifest's reader returns them
// (sensor frame, own times, no range limit applied) and the trajectory as poses in its local
// ENU frame, with a manifest of their own:
//
//   pcd-sweeps   <out>/sweeps/<stamp>.pcd, one per sweep_s of points (the PJLab / Hesai
//                layout: x y z intensity ring timestamp, absolute times),
//                <out>/trajectory.txt ("pose-text"), <out>/flight.yaml.
//
// Unix times need the GPS week (the points only carry seconds of week): `gps_week`, e.g. a
// simulation's SimulationTruth::gps_week.

#include <cstdint>
#include <string>

#include "core/lidar/pcd.h"
#include "core/util/progress.h"

namespace boresight {

struct FlightExportOptions {
  PcdData pcd_data = PcdData::kBinaryCompressed;
  double sweep_s = 0.1;  // points per file: this much time, s
  int gps_week = 0;      // of the flight's times (Unix time = GPS week + seconds of week - leap)
  // Times written: Unix seconds (as drivers and ROS write them; float64 holds them to 0.24 us)
  // or GPS seconds of week (exact).
  TimeSystem time_system = TimeSystem::kUnix;
};

struct FlightExportSummary {
  std::string manifest_path;
  std::string lidar_path;  // the sweeps folder
  std::string trajectory_path;
  std::uint64_t points = 0;
  std::uint64_t sweeps = 0;
  std::uint64_t trajectory_records = 0;
};

// A ROS 1 bag (<out>/flight.bag + <out>/flight.yaml) or a ROS 2 bag (the folder
// <out>/flight_bag/ with metadata.yaml and flight_bag_0.db3, CDR messages, + <out>/flight.yaml;
// core/lidar/ros2_bag.h): the LiDAR as
// velodyne_msgs/VelodyneScan on /velodyne_packets (the capture's raw data packets, one scan per
// sweep_s, each packet stamped with its pcap record time; Velodyne pcap sources only) or as
// sensor_msgs/PointCloud2 on /points (x y z intensity: float32, ring: uint16, time: float32 s
// after the header stamp, as velodyne_pointcloud publishes), and the trajectory as
// nav_msgs/Odometry on /odom (odom -> base_link) or tf2_msgs/TFMessage on /tf (map ->
// base_link), stamps in Unix time.
struct RosBagExportOptions {
  bool velodyne_scan = false;  // else PointCloud2
  bool tf = false;             // else Odometry
  bool ros2 = false;           // else ROS 1
  double sweep_s = 0.1;
  int gps_week = 0;
};
FlightExportSummary ExportFlightAsRosBag(const std::string& manifest_path,
                                         const std::string& out_dir,
                                         const RosBagExportOptions& options,
                                         ProgressSink* progress = nullptr);

// Reads the flight of `manifest_path` and writes it as PCD sweeps + pose text into out_dir
// (created if missing; must not be the source manifest's folder). Throws Error; Cancelled when
// `progress` asks.
FlightExportSummary ExportFlightAsPcdSweeps(const std::string& manifest_path,
                                            const std::string& out_dir,
                                            const FlightExportOptions& options,
                                            ProgressSink* progress = nullptr);

}  // namespace boresight

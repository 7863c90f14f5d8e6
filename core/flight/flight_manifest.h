#pragma once
// The flight manifest `flight.yaml`: which recordings make up one flight and how their times
// relate. It is the contract between the flight layer, the simulator and the engine.
//
//   boresight_flight: 1            # schema version (int); other values are rejected
//   name: demo                     # free text
//   lidar:
//     path: lidar.pcap             # relative to the manifest's folder (absolute allowed); a
//                                  # folder for pcd-sweeps
//     format: velodyne-pcap        # velodyne-pcap | pcd-sweeps | ros1-bag | ros2-bag
//                                  # (OpenLidarReader, core/lidar/lidar_reader.h) | las
//                                  # (ManifestLidarFormats); ros2-bag: the bag's folder or .db3
//     model: VLP-16                # VLP-16 | VLP-32C | HDL-32E
//     calibration_xml: ""          # optional Velodyne XML, relative to the manifest
//     return_mode: strongest       # informational
//     time_field: auto             # point clouds: the per-point time field
//                                  # (core/lidar/point_fields.h)
//     time_system: unix            # point clouds' absolute times and ROS stamps: unix | gps-sow
//     topic: /velodyne_packets     # bags: the LiDAR topic (default: the bag's only one)
//     # format: las: georeferenced LAS strips instead (core/flight/las_lidar_reader.h)
//     paths: [a.las, b.las]        # one or more LAS 1.2-1.4 files (or path: for one)
//     crs: EPSG:32611              # for files that state no CRS (core/geometry/crs.h)
//     model: other                 # or a Velodyne model: laser ids from the beam elevation
//   trajectory:
//     path: trajectory.out
//     format: sbet                 # sbet | novatel-ascii | ascii | pose-text | pose-3x4-text |
//                                  # ros1-bag | ros2-bag (TrajectoryFormats(); pose files:
//                                  # core/nav/pose_text.h; bags: core/lidar/ros_bag_readers.h)
//     origin: {latitude_deg: 31.0, longitude_deg: 121.0, height_m: 10.0}
//                                  # pose files and bags: geodetic origin of their local ENU
//                                  # frame (required for them, refused for the others)
//     time_system: unix            # pose files' numeric times, bags' stamps: unix | gps-sow
//     topic: /odom                 # bags: Odometry, PoseStamped, TF or NavSatFix topic
//                                  # (default: the only Odometry/PoseStamped/NavSatFix topic;
//                                  # /tf with the frames)
//     orientation_topic: /imu      # bags, NavSatFix: the sensor_msgs/Imu topic of the
//                                  # orientations (default: the only Imu topic)
//     parent_frame: odom           # bags' TF topics: the transform parent -> child that
//     child_frame: base_link       # is the body's pose
//     utc_offset_h: 0              # pose files' clock-time stamps: local clock minus UTC, h
//     # format ascii: any column layout (core/nav/ascii_trajectory.h, AsciiColumnMap)
//     columns: {time: 1, latitude: 2, longitude: 3, height: 4, roll: 5, pitch: 6, heading: 7}
//                                  # from 1; or easting/northing (+ crs); week for gps-week-sow;
//                                  # optional north_velocity, east_velocity, up_velocity (m/s)
//     time_type: gps-sow           # gps-sow | gps-week-sow | utc-sow | unix (leap seconds below)
//     angle_units: deg             # deg | rad (angles, latitude and longitude)
//     skip_lines: 0                # header lines, or auto (every line before the first record)
//     preset: pospac-export        # or inertial-explorer: a named layout (AsciiColumnMap::
//                                  # FromPreset); keys given beside it override it
//     crs: EPSG:32611              # of easting/northing (UTM)
//     position_error_sigma_m: 0.03 # optional: the trajectory's slowly wandering position
//                                  # error, 1 sigma per axis (0: none, e.g. a simulation)
//     position_error_correlation_time_s: 60  # optional: how long that error takes to change
//   time:
//     leap_seconds: 18             # GPS - UTC, s
//     lidar_time_offset_s: 0.0     # added to LiDAR times to put them on the trajectory's base
//   initial_body_from_lidar: {roll_deg: 0, pitch_deg: 0, yaw_deg: 0, x_m: 0, y_m: 0, z_m: 0}
//   # format las only, required there: what the strips were georeferenced with; the points were
//   # placed with the pose at LAS time + lidar_time_offset_s (default 0)
//   production_body_from_lidar: {roll_deg: 0, ..., z_m: 0, lidar_time_offset_s: 0}
//
// With format las, time.lidar_time_offset_s defaults to the production's offset and
// initial_body_from_lidar to the production extrinsics.
//
// Required keys: boresight_flight, lidar.path (or lidar.paths for las), lidar.format,
// trajectory.path, trajectory.format. The others default to the values above (extrinsics to 0).
// Unknown keys are errors (a misspelt key must not be silently ignored). Numbers must be finite;
// initial lever-arm components must lie within +-10 m and angles within +-360 deg
// (InitialExtrinsicProblem, core/geometry/pose.h).

#include <string>
#include <vector>

#include "core/geometry/pose.h"
#include "core/nav/ascii_trajectory.h"

namespace boresight {

constexpr int kFlightManifestSchemaVersion = 1;

// Trajectory formats LoadTrajectory (core/flight/flight.h) reads.
// "sbet" (core/nav/sbet.h), "novatel-ascii" and "ascii" (core/nav/ascii_trajectory.h),
// "pose-text" and "pose-3x4-text" (core/nav/pose_text.h), "ros1-bag", "ros2-bag"
// (core/lidar/ros_bag_readers.h).
const std::vector<std::string>& TrajectoryFormats();
// LiDAR models the manifest accepts.
const std::vector<std::string>& LidarModels();  // {"VLP-16", "VLP-32C", "HDL-32E"}
// LiDAR formats the manifest accepts: the readers' (LidarFormats(), core/lidar/lidar_reader.h)
// and "las" (georeferenced strips, read through the trajectory: OpenFlightLidarReader).
const std::vector<std::string>& ManifestLidarFormats();
// The model name of a LAS source whose scanner is no Velodyne (laser ids are then all 0).
constexpr const char* kOtherLidarModel = "other";

struct LidarSource {
  std::string path;                      // absolute after loading
  std::string format = "velodyne-pcap";  // OpenLidarReader format name
  std::string model = "VLP-16";
  std::string calibration_xml;            // absolute after loading; empty = built-in table
  std::string return_mode = "strongest";  // informational
  std::string time_field = "auto";        // point clouds: per-point time field name or auto
  std::string time_system = "unix";       // point clouds and ROS stamps: unix | gps-sow
  std::string topic;                      // bags: the LiDAR topic (empty: the only one)
  std::vector<std::string> paths;         // format las: every strip, absolute; paths[0] == path
  std::string crs;                        // format las: "EPSG:NNNNN" for files without one
};

struct TrajectorySource {
  std::string path;  // absolute after loading
  std::string format = "sbet";
  // The trajectory's stated slow position error (the prior of the engine's trajectory
  // correction, SolverOptions::trajectory_*): 1 sigma per axis, m, and correlation time, s.
  // Negative: not stated (the options' values apply).
  double position_error_sigma_m = -1.0;
  double position_error_correlation_time_s = -1.0;
  // Pose files (pose-text, pose-3x4-text): the geodetic origin of their local ENU frame, the
  // time system of numeric times, the UTC offset of clock-time stamps.
  bool has_origin = false;
  double origin_latitude_deg = 0.0;
  double origin_longitude_deg = 0.0;
  double origin_height_m = 0.0;  // ellipsoidal
  std::string time_system = "unix";
  double utc_offset_h = 0.0;
  // Bags: the trajectory topic (empty: the only Odometry / PoseStamped / NavSatFix one), for
  // NavSatFix the Imu topic of the orientations (empty: the only one), and for TF
  // topics the transform's parent and child frames.
  std::string topic;
  std::string orientation_topic;
  std::string parent_frame;
  std::string child_frame;
  int leap_seconds = 18;  // GPS - UTC, s: a copy of FlightManifest::leap_seconds
  AsciiColumnMap ascii;   // format "ascii" (leap_seconds: the manifest's time.leap_seconds)
};

struct FlightManifest {
  int schema_version = kFlightManifestSchemaVersion;
  std::string name;
  std::string manifest_path;  // absolute path of the file it was loaded from (or saved to)
  LidarSource lidar;
  TrajectorySource trajectory;
  int leap_seconds = 18;             // GPS - UTC, s
  double lidar_time_offset_s = 0.0;  // added to LiDAR times, s
  Extrinsics initial_body_from_lidar;
  // Format las: the extrinsics and time offset the strips were georeferenced with.
  Extrinsics production_body_from_lidar;
  double production_lidar_time_offset_s = 0.0;  // pose taken at LAS time + this, s
};

// Reads and checks a manifest (`path`: the manifest, or a folder holding its flight.yaml);
// makes its paths absolute. Throws Error naming the file and the key that is missing, has the
// wrong type or value, or names a file that does not exist.
FlightManifest LoadFlightManifest(const std::string& path);

// Writes `manifest` to `path` atomically. Paths inside the manifest's folder are written
// relative to it, others absolute. Relative paths in `manifest` are taken relative to the
// folder of manifest.manifest_path (or written unchanged when that is empty). Throws Error.
void SaveFlightManifest(const FlightManifest& manifest, const std::string& path);

}  // namespace boresight

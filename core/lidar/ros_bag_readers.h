#pragma once
// A flight's LiDAR points and poses from a ROS 1 bag (core/lidar/ros_bag.h) or a ROS 2 bag
// (core/lidar/ros2_bag.h), messages decoded by core/lidar/ros_messages.h; the same message
// types from both (ROS 2's pkg/msg/Type names).
//
// LiDAR ("ros1-bag" | "ros2-bag", options.topic or the bag's only LiDAR topic):
//  - velodyne_msgs/VelodyneScan: every packet through the Velodyne decoder
//    (DecodeVelodyneDataPacket), so each firing keeps its own time; the packet's ROS stamp
//    (Unix UTC) places its "us past the hour". The model comes from the product id (0x22 VLP-16,
//    0x28 VLP-32C; 0x21: options.model decides between the HDL-32E and early VLP-16s).
//  - sensor_msgs/PointCloud2 with a per-point time field (core/lidar/point_fields.h): relative
//    times are added to the message's header stamp; absolute ones are in options.time_system.
//    A cloud without one is refused. x, y, z (floats) required; intensity|reflectivity and
//    ring|laser_id|line optional. Big-endian clouds are refused.
// ROS stamps are Unix UTC seconds (options.time_system "gps-sow" for drivers that stamp GPS
// seconds of week; VelodyneScan needs Unix stamps).
//
// Poses (a trajectory): nav_msgs/Odometry, geometry_msgs/PoseStamped (the pose of the body in
// the message's frame), or geometry_msgs/TransformStamped / tf2_msgs/TFMessage transforms
// parent -> child (the pose of child in parent); in a local ENU frame, stamped with the
// message's header stamp. Sorted by stamp; repeated stamps are kept once.
// Or sensor_msgs/NavSatFix + sensor_msgs/Imu: the fixes' latitude, longitude and ellipsoidal
// altitude put into the local frame (options.frame), linearly interpolated to the Imu stamps
// within the fixes' span; the Imu orientation is the body's in ENU at its position (REP 145;
// orientation_covariance[0] = -1, no orientation, is refused). Fixes with status < 0 (no fix)
// are dropped. Both topics are checked for gaps.
//
// Errors name the file, the topic and the problem: no such topic (listing the bag's), no LiDAR
// topic or several, a message that does not decode, a cloud without a time field, no poses, a
// pose stream with a gap longer than max_gap_s.

#include <memory>
#include <string>
#include <vector>

#include "core/geometry/geodesy.h"
#include "core/geometry/pose.h"
#include "core/lidar/lidar_reader.h"
#include "core/util/gps_time.h"

namespace boresight {

std::unique_ptr<LidarReader> OpenRosBagLidarReader(const std::string& path,
                                                   const LidarReaderOptions& options);

struct RosPoseOptions {
  std::string format = "ros1-bag";  // or "ros2-bag"
  // Empty: the bag's only Odometry / PoseStamped / NavSatFix topic, else /tf.
  std::string topic;
  // NavSatFix: the Imu topic of the orientations (empty: the bag's only Imu topic).
  std::string orientation_topic;
  // NavSatFix: the local ENU frame the fixes are put in (required for them).
  const LocalTangentFrame* frame = nullptr;
  std::string parent_frame;  // TF: the transform's parent frame (required for TF topics)
  std::string child_frame;   // TF: its child frame (required for TF topics)
  TimeSystem time_system = TimeSystem::kUnix;
  int leap_seconds = 18;
  double max_gap_s = 0.5;  // a longer interval between poses is an error, s
};

struct StampedPose {
  double time_gps_sow = 0.0;
  Rigid3d local_from_body;
};

// The poses of a bag's trajectory topic, in time order. Throws Error.
std::vector<StampedPose> ReadRosBagPoses(const std::string& path, const RosPoseOptions& options,
                                         std::string* topic_used = nullptr);

}  // namespace boresight

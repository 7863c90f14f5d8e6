#pragma once
// The ROS messages boresight reads from bags, decoded from (and encoded to) their two wire
// formats ourselves (core/lidar/ros_serialization.h): ROS 1's serialisation and ROS 2's CDR.
// The structs are the same for both; ROS 1's Header.seq is 0 for ROS 2. No generated message
// headers are needed (velodyne_msgs is not packaged by Debian), so any bag is read by type
// name, whatever package versions recorded it.
//
//   sensor_msgs/PointCloud2        header, height, width, fields, is_bigendian, point_step,
//                                  row_step, data, is_dense
//   velodyne_msgs/VelodyneScan     header, packets[] {stamp, uint8[1206] data}
//   nav_msgs/Odometry              header, child_frame_id, pose (with covariance), twist
//   geometry_msgs/PoseStamped      header, pose
//   geometry_msgs/TransformStamped header, child_frame_id, transform
//   tf2_msgs/TFMessage             transforms[] (TransformStamped)
//   sensor_msgs/NavSatFix          header, status {int8 status, uint16 service}, latitude,
//                                  longitude, altitude, float64[9] position_covariance,
//                                  uint8 position_covariance_type
//   sensor_msgs/Imu                header, orientation, float64[9] orientation_covariance,
//                                  angular_velocity, float64[9], linear_acceleration, float64[9]
// (ROS 2 names them pkg/msg/Type.)
//
// Decoders throw RosDecodeError (a message) for bytes that do not hold the type.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/lidar/point_fields.h"

namespace boresight {

struct RosDecodeError : std::runtime_error {
  explicit RosDecodeError(const std::string& message) : std::runtime_error(message) {}
};

// A message's wire format. Decoders take kRos1 or either CDR value: a CDR message's own
// encapsulation header gives its byte order.
enum class RosWire { kRos1, kCdrLittleEndian, kCdrBigEndian };

struct RosTime {
  std::uint32_t sec = 0;
  std::uint32_t nsec = 0;
  std::int64_t Nanoseconds() const { return std::int64_t{sec} * 1000000000 + nsec; }
  static RosTime FromNanoseconds(std::int64_t ns);
};

struct RosHeader {
  std::uint32_t seq = 0;  // ROS 1 only
  RosTime stamp;
  std::string frame_id;
};

struct RosPointCloud2 {
  RosHeader header;
  std::uint32_t height = 1;
  std::uint32_t width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;
  std::uint32_t row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = true;
};

constexpr std::size_t kVelodynePacketBytes = 1206;

struct RosVelodynePacket {
  RosTime stamp;
  const std::uint8_t* data = nullptr;  // 1206 bytes inside the decoded message's buffer
};

struct RosVelodyneScan {
  RosHeader header;
  std::vector<RosVelodynePacket> packets;
};

// A stamped pose: Odometry, PoseStamped, TransformStamped (parent = header.frame_id).
struct RosStampedPose {
  RosHeader header;
  std::string child_frame_id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // parent_from_child
};

// sensor_msgs/NavSatFix: a GNSS fix. status < 0 (STATUS_NO_FIX = -1) means no fix.
struct RosNavSatFix {
  RosHeader header;
  std::int8_t status = 0;
  std::uint16_t service = 1;  // SERVICE_GPS
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;                      // above the WGS 84 ellipsoid
  std::array<double, 9> position_covariance{};  // m^2, ENU, row-major
  std::uint8_t position_covariance_type = 0;
};

// sensor_msgs/Imu. orientation_covariance[0] == -1 means the IMU gives no orientation.
struct RosImu {
  RosHeader header;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // world (ENU)_from_imu
  std::array<double, 9> orientation_covariance{};
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();
  std::array<double, 9> angular_velocity_covariance{};
  Eigen::Vector3d linear_acceleration_m_s2 = Eigen::Vector3d::Zero();
  std::array<double, 9> linear_acceleration_covariance{};
};

// Message type names (ROS 1 and ROS 2), ROS 1 MD5 sums and full definitions (as a ROS 1
// bag's connection records hold them): core/lidar/ros_message_types.cc.
struct RosMessageType {
  const char* name;       // ROS 1, e.g. "sensor_msgs/PointCloud2"
  const char* ros2_name;  // e.g. "sensor_msgs/msg/PointCloud2"
  const char* md5;
  const char* definition;
};
const RosMessageType& RosPointCloud2Type();
const RosMessageType& RosVelodyneScanType();
const RosMessageType& RosOdometryType();
const RosMessageType& RosPoseStampedType();
const RosMessageType& RosTransformStampedType();
const RosMessageType& RosTfMessageType();
const RosMessageType& RosNavSatFixType();
const RosMessageType& RosImuType();
// A type name without ROS 2's "/msg/": "sensor_msgs/msg/Imu" -> "sensor_msgs/Imu".
std::string RosTypeWithoutMsg(const std::string& type);

// Decoders: `bytes` must outlive the result where it points into them (VelodyneScan).
RosPointCloud2 DecodePointCloud2(const std::vector<std::uint8_t>& bytes,
                                 RosWire wire = RosWire::kRos1);
RosVelodyneScan DecodeVelodyneScan(const std::vector<std::uint8_t>& bytes,
                                   RosWire wire = RosWire::kRos1);
RosStampedPose DecodeOdometry(const std::vector<std::uint8_t>& bytes,
                              RosWire wire = RosWire::kRos1);
RosStampedPose DecodePoseStamped(const std::vector<std::uint8_t>& bytes,
                                 RosWire wire = RosWire::kRos1);
RosStampedPose DecodeTransformStamped(const std::vector<std::uint8_t>& bytes,
                                      RosWire wire = RosWire::kRos1);
std::vector<RosStampedPose> DecodeTfMessage(const std::vector<std::uint8_t>& bytes,
                                            RosWire wire = RosWire::kRos1);
RosNavSatFix DecodeNavSatFix(const std::vector<std::uint8_t>& bytes, RosWire wire = RosWire::kRos1);
RosImu DecodeImu(const std::vector<std::uint8_t>& bytes, RosWire wire = RosWire::kRos1);
// PointCloud2 datatype codes 1..8 <-> ScalarType (false for others).
bool ScalarTypeFromRos(std::uint8_t datatype, ScalarType* type);
std::uint8_t RosDatatypeOf(ScalarType type);

// Encoders (the simulator's bags and tests).
std::vector<std::uint8_t> EncodePointCloud2(const RosPointCloud2& cloud,
                                            RosWire wire = RosWire::kRos1);
std::vector<std::uint8_t> EncodeVelodyneScan(const RosHeader& header,
                                             const std::vector<RosTime>& stamps,
                                             const std::vector<std::vector<std::uint8_t>>& packets,
                                             RosWire wire = RosWire::kRos1);
std::vector<std::uint8_t> EncodeOdometry(const RosStampedPose& pose, RosWire wire = RosWire::kRos1);
std::vector<std::uint8_t> EncodePoseStamped(const RosStampedPose& pose,
                                            RosWire wire = RosWire::kRos1);
std::vector<std::uint8_t> EncodeTransformStamped(const RosStampedPose& pose,
                                                 RosWire wire = RosWire::kRos1);
std::vector<std::uint8_t> EncodeTfMessage(const std::vector<RosStampedPose>& transforms,
                                          RosWire wire = RosWire::kRos1);
std::vector<std::uint8_t> EncodeNavSatFix(const RosNavSatFix& fix, RosWire wire = RosWire::kRos1);
std::vector<std::uint8_t> EncodeImu(const RosImu& imu, RosWire wire = RosWire::kRos1);

}  // namespace boresight

#pragma once
// The ROS 1 messages boresight reads from bags, decoded from (and encoded to) their
// serialisation ourselves: little-endian scalars, strings and variable arrays as a uint32
// length + the elements, fixed arrays without a length, nested messages inline. No generated
// message headers are needed (velodyne_msgs is not packaged by Debian), so any bag is read by
// type name, whatever package versions recorded it.
//
//   sensor_msgs/PointCloud2        header, height, width, fields, is_bigendian, point_step,
//                                  row_step, data, is_dense
//   velodyne_msgs/VelodyneScan     header, packets[] {stamp, uint8[1206] data}
//   nav_msgs/Odometry              header, child_frame_id, pose (with covariance), twist
//   geometry_msgs/PoseStamped      header, pose
//   geometry_msgs/TransformStamped header, child_frame_id, transform
//   tf2_msgs/TFMessage             transforms[] (TransformStamped)
//
// Decoders throw RosDecodeError (a message) for bytes that do not hold the type.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/lidar/point_fields.h"

namespace boresight {

struct RosDecodeError : std::runtime_error {
  explicit RosDecodeError(const std::string& message) : std::runtime_error(message) {}
};

struct RosTime {
  std::uint32_t sec = 0;
  std::uint32_t nsec = 0;
  std::int64_t Nanoseconds() const { return std::int64_t{sec} * 1000000000 + nsec; }
  static RosTime FromNanoseconds(std::int64_t ns);
};

struct RosHeader {
  std::uint32_t seq = 0;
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

// Message type names, MD5 sums and full definitions (as a bag's connection records hold them).
struct RosMessageType {
  const char* name;
  const char* md5;
  const char* definition;
};
const RosMessageType& RosPointCloud2Type();
const RosMessageType& RosVelodyneScanType();
const RosMessageType& RosOdometryType();
const RosMessageType& RosPoseStampedType();
const RosMessageType& RosTransformStampedType();
const RosMessageType& RosTfMessageType();

// Decoders: `bytes` must outlive the result where it points into them (VelodyneScan).
RosPointCloud2 DecodePointCloud2(const std::vector<std::uint8_t>& bytes);
RosVelodyneScan DecodeVelodyneScan(const std::vector<std::uint8_t>& bytes);
RosStampedPose DecodeOdometry(const std::vector<std::uint8_t>& bytes);
RosStampedPose DecodePoseStamped(const std::vector<std::uint8_t>& bytes);
std::vector<RosStampedPose> DecodeTfMessage(const std::vector<std::uint8_t>& bytes);
// PointCloud2 datatype codes 1..8 <-> ScalarType (false for others).
bool ScalarTypeFromRos(std::uint8_t datatype, ScalarType* type);
std::uint8_t RosDatatypeOf(ScalarType type);

// Encoders (the simulator's bags and tests).
std::vector<std::uint8_t> EncodePointCloud2(const RosPointCloud2& cloud);
std::vector<std::uint8_t> EncodeVelodyneScan(const RosHeader& header,
                                             const std::vector<RosTime>& stamps,
                                             const std::vector<std::vector<std::uint8_t>>& packets);
std::vector<std::uint8_t> EncodeOdometry(const RosStampedPose& pose);
std::vector<std::uint8_t> EncodePoseStamped(const RosStampedPose& pose);
std::vector<std::uint8_t> EncodeTfMessage(const std::vector<RosStampedPose>& transforms);

}  // namespace boresight

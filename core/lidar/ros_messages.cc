#include "core/lidar/ros_messages.h"

#include <cstring>

#include "core/lidar/ros_serialization.h"

namespace boresight {

using ros_wire::Reader;
using ros_wire::Writer;

RosTime RosTime::FromNanoseconds(std::int64_t ns) {
  RosTime t;
  t.sec = static_cast<std::uint32_t>(ns / 1000000000);
  t.nsec = static_cast<std::uint32_t>(ns % 1000000000);
  return t;
}

bool ScalarTypeFromRos(std::uint8_t datatype, ScalarType* type) {
  switch (datatype) {
    case 1:
      *type = ScalarType::kInt8;
      return true;
    case 2:
      *type = ScalarType::kUint8;
      return true;
    case 3:
      *type = ScalarType::kInt16;
      return true;
    case 4:
      *type = ScalarType::kUint16;
      return true;
    case 5:
      *type = ScalarType::kInt32;
      return true;
    case 6:
      *type = ScalarType::kUint32;
      return true;
    case 7:
      *type = ScalarType::kFloat32;
      return true;
    case 8:
      *type = ScalarType::kFloat64;
      return true;
    default:
      return false;
  }
}

std::uint8_t RosDatatypeOf(ScalarType type) {
  switch (type) {
    case ScalarType::kInt8:
      return 1;
    case ScalarType::kUint8:
      return 2;
    case ScalarType::kInt16:
      return 3;
    case ScalarType::kUint16:
      return 4;
    case ScalarType::kInt32:
      return 5;
    case ScalarType::kUint32:
      return 6;
    case ScalarType::kFloat32:
      return 7;
    case ScalarType::kFloat64:
      return 8;
    default:
      return 0;  // 64-bit integers have no PointCloud2 code
  }
}

RosPointCloud2 DecodePointCloud2(const std::vector<std::uint8_t>& bytes, RosWire wire) {
  Reader c(bytes, wire);
  RosPointCloud2 cloud;
  cloud.header = c.Header();
  cloud.height = c.Read<std::uint32_t>("height");
  cloud.width = c.Read<std::uint32_t>("width");
  const std::uint32_t fields = c.Length(13, "fields");
  for (std::uint32_t i = 0; i < fields; ++i) {
    PointField f;
    f.name = c.String("fields.name");
    f.offset = c.Read<std::uint32_t>("fields.offset");
    const std::uint8_t datatype = c.Read<std::uint8_t>("fields.datatype");
    f.count = c.Read<std::uint32_t>("fields.count");
    if (!ScalarTypeFromRos(datatype, &f.type)) {
      throw RosDecodeError("PointCloud2 field '" + f.name + "' has datatype " +
                           std::to_string(datatype) + " (1..8 are defined)");
    }
    cloud.fields.push_back(f);
  }
  cloud.is_bigendian = c.Read<std::uint8_t>("is_bigendian") != 0;
  cloud.point_step = c.Read<std::uint32_t>("point_step");
  cloud.row_step = c.Read<std::uint32_t>("row_step");
  const std::uint32_t n = c.Length(1, "data");
  const std::uint8_t* data = c.Take(n, "data");
  cloud.data.assign(data, data + n);
  cloud.is_dense = c.Read<std::uint8_t>("is_dense") != 0;
  c.Finish("sensor_msgs/PointCloud2");
  return cloud;
}

RosVelodyneScan DecodeVelodyneScan(const std::vector<std::uint8_t>& bytes, RosWire wire) {
  Reader c(bytes, wire);
  RosVelodyneScan scan;
  scan.header = c.Header();
  const std::uint32_t n = c.Length(8 + kVelodynePacketBytes, "packets");
  scan.packets.resize(n);
  for (RosVelodynePacket& p : scan.packets) {
    p.stamp = c.Time("packets.stamp");
    p.data = c.Take(kVelodynePacketBytes, "packets.data");
  }
  c.Finish("velodyne_msgs/VelodyneScan");
  return scan;
}

RosStampedPose DecodeOdometry(const std::vector<std::uint8_t>& bytes, RosWire wire) {
  Reader c(bytes, wire);
  RosStampedPose pose;
  pose.header = c.Header();
  pose.child_frame_id = c.String("child_frame_id");
  pose.position = c.Vector("pose.position");
  pose.orientation = c.Quaternion("pose.orientation");
  c.SkipDoubles(36, "pose.covariance");
  c.SkipDoubles(6 + 36, "twist");
  c.Finish("nav_msgs/Odometry");
  return pose;
}

RosStampedPose DecodePoseStamped(const std::vector<std::uint8_t>& bytes, RosWire wire) {
  Reader c(bytes, wire);
  RosStampedPose pose;
  pose.header = c.Header();
  pose.position = c.Vector("pose.position");
  pose.orientation = c.Quaternion("pose.orientation");
  c.Finish("geometry_msgs/PoseStamped");
  return pose;
}

namespace {

RosStampedPose ReadTransformStamped(Reader& c) {
  RosStampedPose t;
  t.header = c.Header();
  t.child_frame_id = c.String("transforms.child_frame_id");
  t.position = c.Vector("transforms.transform.translation");
  t.orientation = c.Quaternion("transforms.transform.rotation");
  return t;
}

void WriteTransformStamped(const RosStampedPose& t, Writer& w) {
  w.Header(t.header);
  w.String(t.child_frame_id);
  w.Vector(t.position);
  w.Quaternion(t.orientation);
}

template <std::size_t N>
void ReadDoubles(Reader& c, const char* what, std::array<double, N>* values) {
  for (double& v : *values) v = c.Read<double>(what);
}

}  // namespace

RosStampedPose DecodeTransformStamped(const std::vector<std::uint8_t>& bytes, RosWire wire) {
  Reader c(bytes, wire);
  RosStampedPose t = ReadTransformStamped(c);
  c.Finish("geometry_msgs/TransformStamped");
  return t;
}

std::vector<RosStampedPose> DecodeTfMessage(const std::vector<std::uint8_t>& bytes, RosWire wire) {
  Reader c(bytes, wire);
  // A TransformStamped takes at least 8 + 4 + 4 + 56 bytes.
  const std::uint32_t n = c.Length(72, "transforms");
  std::vector<RosStampedPose> transforms(n);
  for (RosStampedPose& t : transforms) t = ReadTransformStamped(c);
  c.Finish("tf2_msgs/TFMessage");
  return transforms;
}

RosNavSatFix DecodeNavSatFix(const std::vector<std::uint8_t>& bytes, RosWire wire) {
  Reader c(bytes, wire);
  RosNavSatFix fix;
  fix.header = c.Header();
  fix.status = c.Read<std::int8_t>("status.status");
  fix.service = c.Read<std::uint16_t>("status.service");
  fix.latitude_deg = c.Read<double>("latitude");
  fix.longitude_deg = c.Read<double>("longitude");
  fix.altitude_m = c.Read<double>("altitude");
  ReadDoubles(c, "position_covariance", &fix.position_covariance);
  fix.position_covariance_type = c.Read<std::uint8_t>("position_covariance_type");
  c.Finish("sensor_msgs/NavSatFix");
  return fix;
}

RosImu DecodeImu(const std::vector<std::uint8_t>& bytes, RosWire wire) {
  Reader c(bytes, wire);
  RosImu imu;
  imu.header = c.Header();
  imu.orientation = c.Quaternion("orientation");
  ReadDoubles(c, "orientation_covariance", &imu.orientation_covariance);
  imu.angular_velocity_rad_s = c.Vector("angular_velocity");
  ReadDoubles(c, "angular_velocity_covariance", &imu.angular_velocity_covariance);
  imu.linear_acceleration_m_s2 = c.Vector("linear_acceleration");
  ReadDoubles(c, "linear_acceleration_covariance", &imu.linear_acceleration_covariance);
  c.Finish("sensor_msgs/Imu");
  return imu;
}

std::vector<std::uint8_t> EncodePointCloud2(const RosPointCloud2& cloud, RosWire wire) {
  Writer w(wire);
  w.Header(cloud.header);
  w.Put(cloud.height);
  w.Put(cloud.width);
  w.Length(cloud.fields.size());
  for (const PointField& f : cloud.fields) {
    w.String(f.name);
    w.Put(f.offset);
    w.Put(RosDatatypeOf(f.type));
    w.Put(f.count);
  }
  w.Put<std::uint8_t>(cloud.is_bigendian ? 1 : 0);
  w.Put(cloud.point_step);
  w.Put(cloud.row_step);
  w.Length(cloud.data.size());
  w.Raw(cloud.data.data(), cloud.data.size());
  w.Put<std::uint8_t>(cloud.is_dense ? 1 : 0);
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodeVelodyneScan(const RosHeader& header,
                                             const std::vector<RosTime>& stamps,
                                             const std::vector<std::vector<std::uint8_t>>& packets,
                                             RosWire wire) {
  Writer w(wire);
  w.Header(header);
  w.Length(packets.size());
  std::vector<std::uint8_t> data;
  for (std::size_t i = 0; i < packets.size(); ++i) {
    w.Time(stamps[i]);
    data = packets[i];
    data.resize(kVelodynePacketBytes, 0);
    w.Raw(data.data(), data.size());
  }
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodeOdometry(const RosStampedPose& pose, RosWire wire) {
  Writer w(wire);
  w.Header(pose.header);
  w.String(pose.child_frame_id);
  w.Vector(pose.position);
  w.Quaternion(pose.orientation);
  w.ZeroDoubles(36 + 6 + 36);  // covariance, twist, covariance
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodePoseStamped(const RosStampedPose& pose, RosWire wire) {
  Writer w(wire);
  w.Header(pose.header);
  w.Vector(pose.position);
  w.Quaternion(pose.orientation);
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodeTransformStamped(const RosStampedPose& pose, RosWire wire) {
  Writer w(wire);
  WriteTransformStamped(pose, w);
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodeTfMessage(const std::vector<RosStampedPose>& transforms,
                                          RosWire wire) {
  Writer w(wire);
  w.Length(transforms.size());
  for (const RosStampedPose& t : transforms) WriteTransformStamped(t, w);
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodeNavSatFix(const RosNavSatFix& fix, RosWire wire) {
  Writer w(wire);
  w.Header(fix.header);
  w.Put(fix.status);
  w.Put(fix.service);
  w.Put(fix.latitude_deg);
  w.Put(fix.longitude_deg);
  w.Put(fix.altitude_m);
  w.Doubles(fix.position_covariance.data(), 9);
  w.Put(fix.position_covariance_type);
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodeImu(const RosImu& imu, RosWire wire) {
  Writer w(wire);
  w.Header(imu.header);
  w.Quaternion(imu.orientation);
  w.Doubles(imu.orientation_covariance.data(), 9);
  w.Vector(imu.angular_velocity_rad_s);
  w.Doubles(imu.angular_velocity_covariance.data(), 9);
  w.Vector(imu.linear_acceleration_m_s2);
  w.Doubles(imu.linear_acceleration_covariance.data(), 9);
  return std::move(w.bytes);
}

}  // namespace boresight

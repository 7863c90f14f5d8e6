#include "core/lidar/ros_messages.h"

#include <cstring>

namespace boresight {
namespace {

#define BORESIGHT_ROS_SEPARATOR \
  "================================================================================\n"

constexpr char kHeaderDefinition[] =
    "MSG: std_msgs/Header\n"
    "uint32 seq\n"
    "time stamp\n"
    "string frame_id\n";
constexpr char kPointDefinition[] =
    "MSG: geometry_msgs/Point\n"
    "float64 x\nfloat64 y\nfloat64 z\n";
constexpr char kQuaternionDefinition[] =
    "MSG: geometry_msgs/Quaternion\n"
    "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
constexpr char kVector3Definition[] =
    "MSG: geometry_msgs/Vector3\n"
    "float64 x\nfloat64 y\nfloat64 z\n";
constexpr char kPoseDefinition[] =
    "MSG: geometry_msgs/Pose\n"
    "Point position\n"
    "Quaternion orientation\n";
constexpr char kTransformDefinition[] =
    "MSG: geometry_msgs/Transform\n"
    "Vector3 translation\n"
    "Quaternion rotation\n";

const std::string& Join(std::initializer_list<const char*> parts) {
  static thread_local std::string text;  // only used while building the statics below
  text.clear();
  bool first = true;
  for (const char* p : parts) {
    if (!first) text += BORESIGHT_ROS_SEPARATOR;
    text += p;
    first = false;
  }
  return text;
}

// Little-endian reader over a message's bytes with bounds checks.
class Cursor {
 public:
  explicit Cursor(const std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}

  const std::uint8_t* Take(std::size_t n, const char* what) {
    if (n > bytes_.size() - at_) {
      throw RosDecodeError(std::string("message ends inside ") + what + " (byte " +
                           std::to_string(at_) + " of " + std::to_string(bytes_.size()) + ")");
    }
    const std::uint8_t* p = bytes_.data() + at_;
    at_ += n;
    return p;
  }
  template <typename T>
  T Read(const char* what) {
    T value;
    std::memcpy(&value, Take(sizeof(T), what), sizeof(T));
    return value;
  }
  std::uint32_t Length(std::size_t element_size, const char* what) {
    const std::uint32_t n = Read<std::uint32_t>(what);
    if (element_size > 0 && n > (bytes_.size() - at_) / element_size) {
      throw RosDecodeError(std::string(what) + ": " + std::to_string(n) +
                           " elements announced, more than the message holds");
    }
    return n;
  }
  std::string String(const char* what) {
    const std::uint32_t n = Length(1, what);
    const std::uint8_t* p = Take(n, what);
    return std::string(reinterpret_cast<const char*>(p), n);
  }
  RosTime Time(const char* what) {
    RosTime t;
    t.sec = Read<std::uint32_t>(what);
    t.nsec = Read<std::uint32_t>(what);
    return t;
  }
  RosHeader Header() {
    RosHeader h;
    h.seq = Read<std::uint32_t>("header.seq");
    h.stamp = Time("header.stamp");
    h.frame_id = String("header.frame_id");
    return h;
  }
  Eigen::Vector3d Vector(const char* what) {
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) v[k] = Read<double>(what);
    return v;
  }
  Eigen::Quaterniond Quaternion(const char* what) {
    double xyzw[4];
    for (double& c : xyzw) c = Read<double>(what);
    return Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  }
  void Skip(std::size_t n, const char* what) { Take(n, what); }
  std::size_t at() const { return at_; }

 private:
  const std::vector<std::uint8_t>& bytes_;
  std::size_t at_ = 0;
};

class Writer {
 public:
  template <typename T>
  void Put(T value) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void String(const std::string& s) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
  void Time(const RosTime& t) {
    Put(t.sec);
    Put(t.nsec);
  }
  void Header(const RosHeader& h) {
    Put(h.seq);
    Time(h.stamp);
    String(h.frame_id);
  }
  void Vector(const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) Put(v[k]);
  }
  void Quaternion(const Eigen::Quaterniond& q) {
    Put(q.x());
    Put(q.y());
    Put(q.z());
    Put(q.w());
  }
  void Zeros(std::size_t n) { bytes.insert(bytes.end(), n, 0); }
  std::vector<std::uint8_t> bytes;
};

void Finish(const Cursor& c, const std::vector<std::uint8_t>& bytes, const char* type) {
  if (c.at() != bytes.size()) {
    throw RosDecodeError(std::string(type) + ": " + std::to_string(bytes.size() - c.at()) +
                         " bytes left over after the message (not this type?)");
  }
}

}  // namespace

RosTime RosTime::FromNanoseconds(std::int64_t ns) {
  RosTime t;
  t.sec = static_cast<std::uint32_t>(ns / 1000000000);
  t.nsec = static_cast<std::uint32_t>(ns % 1000000000);
  return t;
}

const RosMessageType& RosPointCloud2Type() {
  static const std::string definition =
      Join({"Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n"
            "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
            kHeaderDefinition,
            "MSG: sensor_msgs/PointField\nuint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\n"
            "uint8 UINT16  = 4\nuint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\n"
            "uint8 FLOAT64 = 8\nstring name\nuint32 offset\nuint8  datatype\nuint32 count\n"});
  static const RosMessageType type{"sensor_msgs/PointCloud2", "1158d486dd51d683ce2f1be655c3c181",
                                   definition.c_str()};
  return type;
}

const RosMessageType& RosVelodyneScanType() {
  static const std::string definition =
      Join({"Header header\nVelodynePacket[] packets\n", kHeaderDefinition,
            "MSG: velodyne_msgs/VelodynePacket\ntime stamp\nuint8[1206] data\n"});
  static const RosMessageType type{"velodyne_msgs/VelodyneScan", "50804fc9533a0e579e6322c04ae70566",
                                   definition.c_str()};
  return type;
}

const RosMessageType& RosOdometryType() {
  static const std::string definition =
      Join({"Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
            "geometry_msgs/TwistWithCovariance twist\n",
            kHeaderDefinition,
            "MSG: geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n",
            kPoseDefinition, kPointDefinition, kQuaternionDefinition,
            "MSG: geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n",
            "MSG: geometry_msgs/Twist\nVector3  linear\nVector3  angular\n", kVector3Definition});
  static const RosMessageType type{"nav_msgs/Odometry", "cd5e73d190d741a2f92e81eda573aca7",
                                   definition.c_str()};
  return type;
}

const RosMessageType& RosPoseStampedType() {
  static const std::string definition =
      Join({"Header header\nPose pose\n", kHeaderDefinition, kPoseDefinition, kPointDefinition,
            kQuaternionDefinition});
  static const RosMessageType type{"geometry_msgs/PoseStamped", "d3812c3cbc69362b77dc0b19b345f8f5",
                                   definition.c_str()};
  return type;
}

const RosMessageType& RosTransformStampedType() {
  static const std::string definition =
      Join({"Header header\nstring child_frame_id\nTransform transform\n", kHeaderDefinition,
            kTransformDefinition, kVector3Definition, kQuaternionDefinition});
  static const RosMessageType type{"geometry_msgs/TransformStamped",
                                   "b5764a33bfeb3588febc2682852579b0", definition.c_str()};
  return type;
}

const RosMessageType& RosTfMessageType() {
  static const std::string definition =
      Join({"geometry_msgs/TransformStamped[] transforms\n",
            "MSG: geometry_msgs/TransformStamped\nHeader header\nstring child_frame_id\n"
            "Transform transform\n",
            kHeaderDefinition, kTransformDefinition, kVector3Definition, kQuaternionDefinition});
  static const RosMessageType type{"tf2_msgs/TFMessage", "94810edda583a504dfda3829e70d7eec",
                                   definition.c_str()};
  return type;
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

RosPointCloud2 DecodePointCloud2(const std::vector<std::uint8_t>& bytes) {
  Cursor c(bytes);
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
  Finish(c, bytes, "sensor_msgs/PointCloud2");
  return cloud;
}

RosVelodyneScan DecodeVelodyneScan(const std::vector<std::uint8_t>& bytes) {
  Cursor c(bytes);
  RosVelodyneScan scan;
  scan.header = c.Header();
  const std::uint32_t n = c.Length(8 + kVelodynePacketBytes, "packets");
  scan.packets.resize(n);
  for (RosVelodynePacket& p : scan.packets) {
    p.stamp = c.Time("packets.stamp");
    p.data = c.Take(kVelodynePacketBytes, "packets.data");
  }
  Finish(c, bytes, "velodyne_msgs/VelodyneScan");
  return scan;
}

RosStampedPose DecodeOdometry(const std::vector<std::uint8_t>& bytes) {
  Cursor c(bytes);
  RosStampedPose pose;
  pose.header = c.Header();
  pose.child_frame_id = c.String("child_frame_id");
  pose.position = c.Vector("pose.position");
  pose.orientation = c.Quaternion("pose.orientation");
  c.Skip(36 * 8, "pose.covariance");
  c.Skip(6 * 8 + 36 * 8, "twist");
  Finish(c, bytes, "nav_msgs/Odometry");
  return pose;
}

RosStampedPose DecodePoseStamped(const std::vector<std::uint8_t>& bytes) {
  Cursor c(bytes);
  RosStampedPose pose;
  pose.header = c.Header();
  pose.position = c.Vector("pose.position");
  pose.orientation = c.Quaternion("pose.orientation");
  Finish(c, bytes, "geometry_msgs/PoseStamped");
  return pose;
}

std::vector<RosStampedPose> DecodeTfMessage(const std::vector<std::uint8_t>& bytes) {
  Cursor c(bytes);
  // A TransformStamped takes at least 4 + 8 + 4 + 4 + 56 bytes.
  const std::uint32_t n = c.Length(76, "transforms");
  std::vector<RosStampedPose> transforms(n);
  for (RosStampedPose& t : transforms) {
    t.header = c.Header();
    t.child_frame_id = c.String("transforms.child_frame_id");
    t.position = c.Vector("transforms.transform.translation");
    t.orientation = c.Quaternion("transforms.transform.rotation");
  }
  Finish(c, bytes, "tf2_msgs/TFMessage");
  return transforms;
}

std::vector<std::uint8_t> EncodePointCloud2(const RosPointCloud2& cloud) {
  Writer w;
  w.Header(cloud.header);
  w.Put(cloud.height);
  w.Put(cloud.width);
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(cloud.fields.size()));
  for (const PointField& f : cloud.fields) {
    w.String(f.name);
    w.Put(f.offset);
    w.Put(RosDatatypeOf(f.type));
    w.Put(f.count);
  }
  w.Put<std::uint8_t>(cloud.is_bigendian ? 1 : 0);
  w.Put(cloud.point_step);
  w.Put(cloud.row_step);
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(cloud.data.size()));
  w.bytes.insert(w.bytes.end(), cloud.data.begin(), cloud.data.end());
  w.Put<std::uint8_t>(cloud.is_dense ? 1 : 0);
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodeVelodyneScan(
    const RosHeader& header, const std::vector<RosTime>& stamps,
    const std::vector<std::vector<std::uint8_t>>& packets) {
  Writer w;
  w.Header(header);
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(packets.size()));
  for (std::size_t i = 0; i < packets.size(); ++i) {
    w.Time(stamps[i]);
    std::vector<std::uint8_t> data = packets[i];
    data.resize(kVelodynePacketBytes, 0);
    w.bytes.insert(w.bytes.end(), data.begin(), data.end());
  }
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodeOdometry(const RosStampedPose& pose) {
  Writer w;
  w.Header(pose.header);
  w.String(pose.child_frame_id);
  w.Vector(pose.position);
  w.Quaternion(pose.orientation);
  w.Zeros(36 * 8 + 6 * 8 + 36 * 8);  // covariance, twist, covariance
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodePoseStamped(const RosStampedPose& pose) {
  Writer w;
  w.Header(pose.header);
  w.Vector(pose.position);
  w.Quaternion(pose.orientation);
  return std::move(w.bytes);
}

std::vector<std::uint8_t> EncodeTfMessage(const std::vector<RosStampedPose>& transforms) {
  Writer w;
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(transforms.size()));
  for (const RosStampedPose& t : transforms) {
    w.Header(t.header);
    w.String(t.child_frame_id);
    w.Vector(t.position);
    w.Quaternion(t.orientation);
  }
  return std::move(w.bytes);
}

}  // namespace boresight

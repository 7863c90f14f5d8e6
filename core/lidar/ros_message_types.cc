// ROS message type names, ROS 1 MD5 sums and definitions (core/lidar/ros_messages.h). The
// definitions are what a ROS 1 bag's connection records carry (comments left out); the MD5
// sums are ROS 1's, of those definitions (checked against genpy's in the tests).
#include <initializer_list>
#include <string>

#include "core/lidar/ros_messages.h"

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

}  // namespace

const RosMessageType& RosPointCloud2Type() {
  static const std::string definition =
      Join({"Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n"
            "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
            kHeaderDefinition,
            "MSG: sensor_msgs/PointField\nuint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\n"
            "uint8 UINT16  = 4\nuint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\n"
            "uint8 FLOAT64 = 8\nstring name\nuint32 offset\nuint8  datatype\nuint32 count\n"});
  static const RosMessageType type{"sensor_msgs/PointCloud2", "sensor_msgs/msg/PointCloud2",
                                   "1158d486dd51d683ce2f1be655c3c181", definition.c_str()};
  return type;
}

const RosMessageType& RosVelodyneScanType() {
  static const std::string definition =
      Join({"Header header\nVelodynePacket[] packets\n", kHeaderDefinition,
            "MSG: velodyne_msgs/VelodynePacket\ntime stamp\nuint8[1206] data\n"});
  static const RosMessageType type{"velodyne_msgs/VelodyneScan", "velodyne_msgs/msg/VelodyneScan",
                                   "50804fc9533a0e579e6322c04ae70566", definition.c_str()};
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
  static const RosMessageType type{"nav_msgs/Odometry", "nav_msgs/msg/Odometry",
                                   "cd5e73d190d741a2f92e81eda573aca7", definition.c_str()};
  return type;
}

const RosMessageType& RosPoseStampedType() {
  static const std::string definition =
      Join({"Header header\nPose pose\n", kHeaderDefinition, kPoseDefinition, kPointDefinition,
            kQuaternionDefinition});
  static const RosMessageType type{"geometry_msgs/PoseStamped", "geometry_msgs/msg/PoseStamped",
                                   "d3812c3cbc69362b77dc0b19b345f8f5", definition.c_str()};
  return type;
}

const RosMessageType& RosTransformStampedType() {
  static const std::string definition =
      Join({"Header header\nstring child_frame_id\nTransform transform\n", kHeaderDefinition,
            kTransformDefinition, kVector3Definition, kQuaternionDefinition});
  static const RosMessageType type{"geometry_msgs/TransformStamped",
                                   "geometry_msgs/msg/TransformStamped",
                                   "b5764a33bfeb3588febc2682852579b0", definition.c_str()};
  return type;
}

const RosMessageType& RosTfMessageType() {
  static const std::string definition =
      Join({"geometry_msgs/TransformStamped[] transforms\n",
            "MSG: geometry_msgs/TransformStamped\nHeader header\nstring child_frame_id\n"
            "Transform transform\n",
            kHeaderDefinition, kTransformDefinition, kVector3Definition, kQuaternionDefinition});
  static const RosMessageType type{"tf2_msgs/TFMessage", "tf2_msgs/msg/TFMessage",
                                   "94810edda583a504dfda3829e70d7eec", definition.c_str()};
  return type;
}

const RosMessageType& RosNavSatFixType() {
  static const std::string definition =
      Join({"Header header\nNavSatStatus status\nfloat64 latitude\nfloat64 longitude\n"
            "float64 altitude\nfloat64[9] position_covariance\nuint8 COVARIANCE_TYPE_UNKNOWN=0\n"
            "uint8 COVARIANCE_TYPE_APPROXIMATED=1\nuint8 COVARIANCE_TYPE_DIAGONAL_KNOWN=2\n"
            "uint8 COVARIANCE_TYPE_KNOWN=3\nuint8 position_covariance_type\n",
            kHeaderDefinition,
            "MSG: sensor_msgs/NavSatStatus\nint8 STATUS_NO_FIX=-1\nint8 STATUS_FIX=0\n"
            "int8 STATUS_SBAS_FIX=1\nint8 STATUS_GBAS_FIX=2\nint8 status\nuint16 SERVICE_GPS=1\n"
            "uint16 SERVICE_GLONASS=2\nuint16 SERVICE_COMPASS=4\nuint16 SERVICE_GALILEO=8\n"
            "uint16 service\n"});
  static const RosMessageType type{"sensor_msgs/NavSatFix", "sensor_msgs/msg/NavSatFix",
                                   "2d3a8cd499b9b4a0249fb98fd05cfa48", definition.c_str()};
  return type;
}

const RosMessageType& RosImuType() {
  static const std::string definition =
      Join({"Header header\ngeometry_msgs/Quaternion orientation\n"
            "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
            "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
            "float64[9] linear_acceleration_covariance\n",
            kHeaderDefinition, kQuaternionDefinition, kVector3Definition});
  static const RosMessageType type{"sensor_msgs/Imu", "sensor_msgs/msg/Imu",
                                   "6a62c6daae103f4ff57a132d6f95cec2", definition.c_str()};
  return type;
}

std::string RosTypeWithoutMsg(const std::string& type) {
  const std::size_t at = type.find("/msg/");
  return at == std::string::npos ? type : type.substr(0, at) + "/" + type.substr(at + 5);
}

}  // namespace boresight

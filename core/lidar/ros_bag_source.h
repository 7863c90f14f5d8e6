#pragma once
// What the LiDAR and pose readers (core/lidar/ros_bag_readers.h) see of a bag, ROS 1
// (core/lidar/ros_bag.h) or ROS 2 (core/lidar/ros2_bag.h): its topics, and its messages as raw
// serialised bytes in record-time order, streamed. Errors are boresight::Error naming the file
// (and the topic).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/lidar/ros_messages.h"

namespace boresight {

struct RosBagTopic {
  std::string topic;
  std::string type;  // as the bag names it: "sensor_msgs/PointCloud2" or ".../msg/PointCloud2"
  std::string md5;   // ROS 1 only
  std::uint64_t messages = 0;
  double first_time_unix_s = 0.0;  // record times
  double last_time_unix_s = 0.0;
};

struct RosBagMessage {
  std::string topic;
  std::string type;
  std::int64_t record_time_ns = 0;  // when the message was recorded (Unix ns)
  std::vector<std::uint8_t> bytes;  // the serialised message
};

class RosBagSource {
 public:
  virtual ~RosBagSource() = default;
  // The path the bag was opened with (a ROS 2 bag's folder or .db3 file).
  virtual const std::string& path() const = 0;
  // Every topic with its type, message count and time span, by topic name.
  virtual const std::vector<RosBagTopic>& topics() const = 0;
  virtual std::uint64_t file_bytes() const = 0;
  // kRos1, or kCdrLittleEndian for ROS 2 (each message's CDR header gives its byte order).
  virtual RosWire wire() const = 0;
  virtual std::string kind() const = 0;  // "ROS 1 bag" | "ROS 2 bag"
  // Restricts the messages to these topics (in record-time order); must be called before the
  // first Next(). Throws Error naming a topic the bag does not have (and listing those it has).
  virtual void Select(const std::vector<std::string>& topics) = 0;
  // The next selected message; false at the end. Throws Error for a corrupt bag.
  virtual bool Next(RosBagMessage* message) = 0;
  virtual double FractionRead() const = 0;
};

// Opens a bag of format "ros1-bag" (a .bag file) or "ros2-bag" (a rosbag2 folder with
// metadata.yaml, or one of its .db3 files). Throws Error.
std::unique_ptr<RosBagSource> OpenRosBag(const std::string& path, const std::string& format);
// Whether `path` looks like a ROS 2 bag: a folder with metadata.yaml or .db3 files, or a
// file starting with SQLite's header.
bool LooksLikeRos2Bag(const std::string& path);

// The topic to read: `wanted` (which must have one of `types`), or else the bag's only topic of
// one of `types` (ROS 1 names; ROS 2's pkg/msg/Type match them). `what` ("LiDAR") and `key`
// ("lidar.topic") word the errors: no such topic, none or several of the types.
const RosBagTopic& ChooseRosTopic(const RosBagSource& bag, const std::string& wanted,
                                  const std::vector<std::string>& types, const std::string& what,
                                  const std::string& key);
// "topic (type), ..." or "no topics".
std::string RosTopicList(const RosBagSource& bag);
// Text listing of a bag's topics (the CLI's `boresight info`).
std::string DescribeRosBag(const RosBagSource& bag);

}  // namespace boresight

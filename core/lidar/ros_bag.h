#pragma once
// ROS 1 bags (format 2.0) through Debian's librosbag (rosbag_storage): uncompressed, bz2 and
// lz4 chunks. Messages are handed over as raw serialised bytes with their topic, type and
// record time; core/lidar/ros_messages.h decodes them. Only ros_bag.cc sees librosbag.
//
// Reading streams: librosbag loads the bag's index (a few dozen bytes per message), then one
// chunk at a time. Errors (not a bag, truncated, corrupt chunk, no such topic) are
// boresight::Error naming the file (and the topic).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace boresight {

// Whether this build can read and write bags (librosbag was found).
bool RosBagSupported();

struct RosBagTopic {
  std::string topic;
  std::string type;  // e.g. "sensor_msgs/PointCloud2"
  std::string md5;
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

class RosBagReader {
 public:
  // Opens the bag and reads its index. Throws Error.
  explicit RosBagReader(const std::string& path);
  ~RosBagReader();
  RosBagReader(const RosBagReader&) = delete;
  RosBagReader& operator=(const RosBagReader&) = delete;

  const std::string& path() const { return path_; }
  // Every topic with its type, message count and time span, by topic name.
  const std::vector<RosBagTopic>& topics() const { return topics_; }
  std::uint64_t file_bytes() const { return file_bytes_; }

  // Restricts the messages to these topics (in record-time order); must be called before the
  // first Next(). Throws Error naming a topic the bag does not have (and listing those it has).
  void Select(const std::vector<std::string>& topics);
  // The next selected message; false at the end. Throws Error for a corrupt chunk.
  bool Next(RosBagMessage* message);
  double FractionRead() const;

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
  std::vector<RosBagTopic> topics_;
  std::uint64_t file_bytes_ = 0;
};

// Writes a bag of raw messages (uncompressed chunks), in the order given. Throws Error.
class RosBagWriter {
 public:
  explicit RosBagWriter(const std::string& path);
  ~RosBagWriter();
  RosBagWriter(const RosBagWriter&) = delete;
  RosBagWriter& operator=(const RosBagWriter&) = delete;

  void Write(const std::string& topic, std::int64_t record_time_ns, const std::string& type,
             const std::string& md5, const std::string& definition,
             const std::vector<std::uint8_t>& bytes);
  void Close();

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

// Text listing of a bag's topics (the CLI's `boresight info`).
std::string DescribeRosBag(const RosBagReader& bag);

}  // namespace boresight

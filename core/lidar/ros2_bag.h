#pragma once
// ROS 2 bags (rosbag2, storage "sqlite3"), read and written through Debian's libsqlite3:
// a folder with metadata.yaml and one or more .db3 files (split bags, read in the order
// metadata.yaml lists them), or a single .db3 file. Each .db3 holds the tables
//   topics(id, name, type, serialization_format, offered_qos_profiles)
//   messages(id, topic_id, timestamp, data)      timestamp: record time, Unix ns
// and the messages are CDR-encoded (core/lidar/ros_serialization.h). Compressed bags
// (compression_format in metadata.yaml) are refused.
//
// Reading streams: the messages of the selected topics come one at a time in (timestamp, id)
// order, straight from SQLite when the file has an index on timestamp (rosbag2's
// timestamp_idx, ours); otherwise the row ids of the selected messages are sorted first
// (8 bytes per message). Errors (not a bag, truncated or corrupt file, no such topic, a topic
// not in CDR) are boresight::Error naming the file (and the topic).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/lidar/ros_bag_source.h"

namespace boresight {

class Ros2BagReader : public RosBagSource {
 public:
  // Opens the bag and reads its topics and per-topic counts. Throws Error.
  explicit Ros2BagReader(const std::string& path);
  ~Ros2BagReader() override;
  Ros2BagReader(const Ros2BagReader&) = delete;
  Ros2BagReader& operator=(const Ros2BagReader&) = delete;

  const std::string& path() const override { return path_; }
  const std::vector<RosBagTopic>& topics() const override { return topics_; }
  std::uint64_t file_bytes() const override { return file_bytes_; }
  RosWire wire() const override { return RosWire::kCdrLittleEndian; }
  std::string kind() const override { return "ROS 2 bag"; }
  void Select(const std::vector<std::string>& topics) override;
  bool Next(RosBagMessage* message) override;
  double FractionRead() const override;
  // The .db3 files, in reading order.
  const std::vector<std::string>& db3_files() const { return files_; }

 private:
  struct Db3;
  bool OpenNextFile();
  std::string path_;
  std::vector<std::string> files_;
  std::vector<RosBagTopic> topics_;
  std::vector<std::string> serialization_formats_;  // per topic
  std::vector<std::string> selected_;
  std::uint64_t file_bytes_ = 0;
  std::uint64_t total_ = 0, read_ = 0;
  std::size_t next_file_ = 0;
  std::unique_ptr<Db3> db3_;
};

// Writes a ROS 2 bag folder: <folder>/<folder name>_0.db3 (rosbag2's schema, an index on
// timestamp) and, on Close(), <folder>/metadata.yaml. Messages are CDR bytes, in any order.
// Throws Error.
class Ros2BagWriter {
 public:
  explicit Ros2BagWriter(const std::string& folder);
  ~Ros2BagWriter();
  Ros2BagWriter(const Ros2BagWriter&) = delete;
  Ros2BagWriter& operator=(const Ros2BagWriter&) = delete;

  // type: the ROS 2 name, e.g. "sensor_msgs/msg/PointCloud2".
  void Write(const std::string& topic, std::int64_t record_time_ns, const std::string& type,
             const std::vector<std::uint8_t>& cdr);
  void Close();
  const std::string& db3_path() const { return db3_path_; }

 private:
  struct Impl;
  std::string folder_, db3_path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace boresight

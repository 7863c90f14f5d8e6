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

#include "core/lidar/ros_bag_source.h"

namespace boresight {

// Whether this build can read and write bags (librosbag was found).
bool RosBagSupported();

class RosBagReader : public RosBagSource {
 public:
  // Opens the bag and reads its index. Throws Error.
  explicit RosBagReader(const std::string& path);
  ~RosBagReader();
  RosBagReader(const RosBagReader&) = delete;
  RosBagReader& operator=(const RosBagReader&) = delete;

  const std::string& path() const override { return path_; }
  const std::vector<RosBagTopic>& topics() const override { return topics_; }
  std::uint64_t file_bytes() const override { return file_bytes_; }
  RosWire wire() const override { return RosWire::kRos1; }
  std::string kind() const override { return "ROS 1 bag"; }
  void Select(const std::vector<std::string>& topics) override;
  bool Next(RosBagMessage* message) override;
  double FractionRead() const override;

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

}  // namespace boresight

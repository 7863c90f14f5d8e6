#pragma once
// Helpers of the bag tests: errors as text, whole readings, bags of given messages written by
// our ROS 1 or ROS 2 writer.
#include <functional>
#include <string>
#include <vector>

#include "core/lidar/lidar_reader.h"
#include "core/lidar/ros2_bag.h"
#include "core/lidar/ros_bag.h"
#include "core/lidar/ros_messages.h"
#include "core/util/error.h"

namespace boresight {

inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

inline LidarReaderOptions BagOptions(const std::string& format = "ros2-bag") {
  LidarReaderOptions o;
  o.format = format;
  o.min_range_m = 0.0;
  o.max_range_m = 1e6;
  return o;
}

inline LidarPoints ReadAll(const std::string& path, const LidarReaderOptions& options) {
  auto reader = OpenLidarReader(path, options);
  LidarPoints all, batch;
  while (reader->ReadBatch(&batch)) all.insert(all.end(), batch.begin(), batch.end());
  return all;
}

// A message to write into a ROS 1 or ROS 2 bag, encoded for its wire format.
struct TestMessage {
  std::string topic;
  std::int64_t ns;
  const RosMessageType* type;
  std::function<std::vector<std::uint8_t>(RosWire)> encode;
};

inline void WriteBag(const std::string& format, const std::string& path,
                     const std::vector<TestMessage>& messages) {
  if (format == "ros2-bag") {
    Ros2BagWriter bag(path);
    for (const TestMessage& m : messages) {
      bag.Write(m.topic, m.ns, m.type->ros2_name, m.encode(RosWire::kCdrLittleEndian));
    }
    bag.Close();
  } else {
    RosBagWriter bag(path);
    for (const TestMessage& m : messages) {
      bag.Write(m.topic, m.ns, m.type->name, m.type->md5, m.type->definition,
                m.encode(RosWire::kRos1));
    }
    bag.Close();
  }
}

inline std::vector<std::string> BagFormats() {
  if (RosBagSupported()) return {"ros1-bag", "ros2-bag"};
  return {"ros2-bag"};
}

}  // namespace boresight

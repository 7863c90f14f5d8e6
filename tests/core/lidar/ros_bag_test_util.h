#pragma once
// Helpers of the bag tests: errors as text, whole readings, bags of given messages written by
// our ROS 1 or ROS 2 writer.
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/lidar/lidar_reader.h"
#include "core/lidar/pcap_stream.h"
#include "core/lidar/ros2_bag.h"
#include "core/lidar/ros_bag.h"
#include "core/lidar/ros_messages.h"
#include "core/lidar/velodyne_packet.h"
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

// A real Velodyne capture written into a bag of `format` as VelodyneScan messages of 75
// packets, each packet stamped with its pcap record time (as a driver stamps it with the
// system clock). Returns the number of packets written.
inline std::uint64_t WriteCaptureAsVelodyneScans(const std::string& format,
                                                 const std::string& pcap_path,
                                                 const std::string& bag_path) {
  std::vector<TestMessage> messages;
  std::uint64_t packets = 0;
  PcapStream pcap(pcap_path);
  PcapRecord record;
  UdpDatagram udp;
  std::vector<std::vector<std::uint8_t>> scan;
  std::vector<RosTime> stamps;
  auto flush = [&] {
    if (scan.empty()) return;
    RosHeader header;
    header.stamp = stamps.front();
    header.frame_id = "velodyne";
    messages.push_back({"/velodyne_packets", stamps.back().Nanoseconds(), &RosVelodyneScanType(),
                        [header, stamps, scan](RosWire wire) {
                          return EncodeVelodyneScan(header, stamps, scan, wire);
                        }});
    scan.clear();
    stamps.clear();
  };
  while (pcap.Next(&record)) {
    if (!ExtractUdp(pcap.link_type(), record.data, record.captured_bytes, &udp) ||
        udp.size != kVelodyneDataPacketBytes || udp.destination_port != kVelodyneDataPort) {
      continue;
    }
    scan.emplace_back(udp.payload, udp.payload + udp.size);
    stamps.push_back(RosTime::FromNanoseconds(
        static_cast<std::int64_t>(record.time_s) * 1000000000 +
        static_cast<std::int64_t>(record.time_subsec) * (pcap.nanosecond() ? 1 : 1000)));
    ++packets;
    if (scan.size() == 75) flush();
  }
  flush();
  WriteBag(format, bag_path, messages);
  return packets;
}

// The bag written by WriteCaptureAsVelodyneScans reads as the pcap reader reads the capture:
// the same model, the same points, laser ids, intensities and times, bit for bit.
inline void ExpectBagReadsAsTheCapture(const std::string& format, const std::string& pcap_path,
                                       const std::string& model, const std::string& bag_path,
                                       std::uint64_t packets) {
  LidarReaderOptions pcap_options;
  pcap_options.model = model;
  LidarReaderOptions bag_options = BagOptions(format);
  bag_options.model = model;
  bag_options.min_range_m = pcap_options.min_range_m;
  bag_options.max_range_m = pcap_options.max_range_m;
  auto pcap_reader = OpenLidarReader(pcap_path, pcap_options);
  LidarPoints from_pcap, from_bag, batch;
  while (pcap_reader->ReadBatch(&batch)) {
    from_pcap.insert(from_pcap.end(), batch.begin(), batch.end());
  }
  auto bag_reader = OpenLidarReader(bag_path, bag_options);
  while (bag_reader->ReadBatch(&batch)) from_bag.insert(from_bag.end(), batch.begin(), batch.end());
  EXPECT_EQ(bag_reader->stats().sensor_model, pcap_reader->stats().sensor_model) << pcap_path;
  ASSERT_GT(packets, 10u) << pcap_path;
  ASSERT_EQ(from_bag.size(), from_pcap.size()) << pcap_path;
  ASSERT_GT(from_bag.size(), 1000u) << pcap_path;
  for (std::size_t i = 0; i < from_pcap.size(); ++i) {
    ASSERT_EQ(from_bag[i].point_in_lidar_m, from_pcap[i].point_in_lidar_m) << pcap_path << " " << i;
    ASSERT_EQ(from_bag[i].laser_id, from_pcap[i].laser_id) << pcap_path << " " << i;
    ASSERT_EQ(from_bag[i].intensity, from_pcap[i].intensity) << pcap_path << " " << i;
    ASSERT_EQ(from_bag[i].time_gps_sow, from_pcap[i].time_gps_sow) << pcap_path << " " << i;
  }
}

}  // namespace boresight

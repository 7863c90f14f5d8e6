#pragma once
// Streaming access to a LiDAR recording. Readers never hold the whole recording: each
// ReadBatch() call decodes the next packets and returns their points in time order.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/lidar/lidar_point.h"

namespace boresight {

struct LidarReaderOptions {
  std::string format = "velodyne-pcap";  // the manifest's lidar.format
  std::string model = "VLP-16";          // VLP-16, VLP-32C, HDL-32E
  std::string calibration_xml;           // optional Velodyne/VeloView XML; empty = built-in table
  int leap_seconds = 18;                 // GPS - UTC, s
  double min_range_m = 0.5;              // closer returns are dropped (hits on the airframe)
  double max_range_m = 200.0;
  bool keep_second_returns = false;  // dual-return captures: also keep the non-strongest
  // Point clouds (pcd-sweeps): the per-point time field ("auto": by name and type,
  // core/lidar/point_fields.h) and the time system of absolute times ("unix" | "gps-sow").
  std::string time_field = "auto";
  std::string time_system = "unix";
  std::string topic;   // ros1-bag, ros2-bag: the LiDAR topic; empty = the bag's only LiDAR topic
  void Check() const;  // throws Error explaining a bad option
};

// A GNSS fix the LiDAR recorded with its data (a Velodyne position packet's $GPRMC), in the
// LiDAR's time base: what a reader's point times are measured against.
struct LidarGpsFix {
  double time_gps_sow = 0.0;  // the fix's UTC time + leap seconds
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double speed_mps = 0.0;  // over ground
};

struct LidarReadStats {
  std::uint64_t bytes_read = 0;
  std::uint64_t data_packets = 0;  // or sweeps / messages (data_unit)
  std::uint64_t position_packets = 0;
  std::uint64_t other_packets = 0;  // non-Velodyne traffic, skipped
  std::uint64_t points = 0;         // points returned so far
  double first_time_gps_sow = 0.0;
  double last_time_gps_sow = 0.0;
  std::string time_source;   // e.g. "$GPRMC", "pcap timestamps"
  std::string sensor_model;  // as decoded, e.g. "VLP-16"
  std::string notes;         // how the model and the time base were decided
  std::string data_unit;     // what data_packets counts when not Velodyne packets
  // The distinct valid fixes read so far, in file order (at most kMaxGpsFixes: 5.5 hours at
  // one fix per second); empty for formats without them.
  std::vector<LidarGpsFix> gps_fixes;
  static constexpr std::size_t kMaxGpsFixes = 20000;
  // One paragraph for logs and reports: model, packet counts, points, time span and source.
  std::string BriefReport() const;
};

class LidarReader {
 public:
  virtual ~LidarReader() = default;
  // Clears `batch` and fills it with the next points (time order). Returns false at the end
  // of the recording (batch then empty). Throws Error naming the file, the byte offset and
  // the problem for bad input.
  virtual bool ReadBatch(LidarPoints* batch) = 0;
  // Fraction of the file consumed, for progress bars.
  virtual double FractionRead() const = 0;
  virtual const LidarReadStats& stats() const = 0;
};

// Opens `path` with the reader for options.format. Throws Error for unknown formats and
// unreadable files. Formats:
//  - "velodyne-pcap" (core/lidar/velodyne_decoder.h explains the model detection and the GPS
//    time; batches hold the points of up to 64 data packets; with options.model the decoder
//    only breaks ties the file cannot decide);
//  - "pcd-sweeps": a folder of PCD files, one sweep each, read in file-name order (or one PCD
//    file); one batch per sweep (core/lidar/pcd_sweeps.h);
//  - "ros1-bag", "ros2-bag": a ROS 1 bag's (.bag) or ROS 2 bag's (folder or .db3)
//    sensor_msgs/PointCloud2 or velodyne_msgs/VelodyneScan topic; one batch per message
//    (core/lidar/ros_bag_readers.h).
const std::vector<std::string>&
LidarFormats();  // {"velodyne-pcap", "pcd-sweeps", "ros1-bag", "ros2-bag"}
std::unique_ptr<LidarReader> OpenLidarReader(const std::string& path,
                                             const LidarReaderOptions& options);

}  // namespace boresight

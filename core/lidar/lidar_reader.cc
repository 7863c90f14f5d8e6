#include "core/lidar/lidar_reader.h"

#include <algorithm>
#include <cstdio>

#include "core/lidar/pcd_sweeps.h"
#include "core/lidar/point_fields.h"
#include "core/lidar/ros_bag_readers.h"
#include "core/lidar/velodyne_decoder.h"
#include "core/util/error.h"

namespace boresight {
namespace {

constexpr int kPacketsPerBatch = 64;

class VelodynePcapLidarReader : public LidarReader {
 public:
  VelodynePcapLidarReader(const std::string& path, const LidarReaderOptions& options)
      : options_(options), decoder_(path, DecoderOptions(options)) {
    Refresh();
  }

  bool ReadBatch(LidarPoints* batch) override {
    batch->clear();
    int packets = 0;
    while (packets < kPacketsPerBatch || batch->empty()) {
      if (!decoder_.NextPacket(&packet_)) break;
      ++packets;
      const std::size_t first = batch->size();
      for (const VelodyneReturn& r : packet_.returns) {
        if (r.return_index != 0 && !options_.keep_second_returns) continue;
        if (r.distance_m < options_.min_range_m || r.distance_m > options_.max_range_m) continue;
        LidarPoint point;
        point.time_gps_sow = r.time_gps_sow;
        point.point_in_lidar_m = r.point_in_lidar_m;
        point.intensity = r.intensity;
        point.laser_id = r.laser_id;
        point.return_index = r.return_index;
        batch->push_back(point);
      }
      if (packet_.return_mode == VelodyneReturnMode::kDual) {
        // The two returns of a firing sit in paired blocks: restore time order.
        std::stable_sort(batch->begin() + static_cast<std::ptrdiff_t>(first), batch->end(),
                         [](const LidarPoint& a, const LidarPoint& b) {
                           return a.time_gps_sow < b.time_gps_sow;
                         });
      }
    }
    if (!batch->empty()) {
      if (stats_.points == 0) stats_.first_time_gps_sow = batch->front().time_gps_sow;
      stats_.last_time_gps_sow = batch->back().time_gps_sow;
      stats_.points += batch->size();
    }
    Refresh();
    return !batch->empty();
  }

  double FractionRead() const override { return decoder_.FractionRead(); }
  const LidarReadStats& stats() const override { return stats_; }

 private:
  static VelodyneDecoderOptions DecoderOptions(const LidarReaderOptions& options) {
    options.Check();
    VelodyneDecoderOptions d;
    d.model = options.model;
    d.calibration_xml = options.calibration_xml;
    d.leap_seconds = options.leap_seconds;
    return d;
  }
  void Refresh() {
    const VelodyneDecodeStats& d = decoder_.stats();
    stats_.bytes_read = d.bytes_read;
    stats_.data_packets = d.data_packets;
    stats_.position_packets = d.position_packets;
    stats_.other_packets = d.other_packets;
    stats_.time_source = d.time_source;
    stats_.sensor_model = ToString(d.model);
    stats_.notes = d.notes;
    stats_.gps_fixes.insert(
        stats_.gps_fixes.end(),
        d.gps_fixes.begin() + static_cast<std::ptrdiff_t>(stats_.gps_fixes.size()),
        d.gps_fixes.end());
  }

  LidarReaderOptions options_;
  VelodynePcapDecoder decoder_;
  VelodynePacket packet_;
  LidarReadStats stats_;
};

}  // namespace

std::string LidarReadStats::BriefReport() const {
  char span[96];
  std::snprintf(span, sizeof(span), "GPS seconds of week %.6f .. %.6f (%.3f s)", first_time_gps_sow,
                last_time_gps_sow, last_time_gps_sow - first_time_gps_sow);
  if (data_packets == 0 && sensor_model.rfind("LAS", 0) == 0) {
    return sensor_model + ": " + std::to_string(points) + " points, " + std::to_string(bytes_read) +
           " bytes of point records; " + span + "; time from " + time_source +
           (notes.empty() ? "" : "; " + notes);
  }
  const std::string counts = data_unit.empty()
                                 ? std::to_string(data_packets) + " data + " +
                                       std::to_string(position_packets) + " position packets (" +
                                       std::to_string(other_packets) + " other skipped)"
                                 : std::to_string(data_packets) + " " + data_unit;
  return (sensor_model.empty() ? std::string("LiDAR") : sensor_model) + ": " + counts + ", " +
         std::to_string(points) + " points, " + std::to_string(bytes_read) + " bytes; " + span +
         "; time from " + time_source + (notes.empty() ? "" : "; " + notes);
}

const std::vector<std::string>& LidarFormats() {
  static const std::vector<std::string> formats = {"velodyne-pcap", "pcd-sweeps", "ros1-bag",
                                                   "ros2-bag"};
  return formats;
}

void LidarReaderOptions::Check() const {
  std::string supported;
  for (const std::string& f : LidarFormats()) supported += (supported.empty() ? "" : ", ") + f;
  Require(std::find(LidarFormats().begin(), LidarFormats().end(), format) != LidarFormats().end(),
          "lidar format: '" + format + "' is not supported (supported: " + supported + ")");
  TimeSystem system;
  Require(ParseTimeSystem(time_system, &system),
          "lidar time_system: '" + time_system + "' is not one of unix, gps-sow");
  VelodyneModel m;
  Require(model == "auto" || VelodyneModelFromString(model, &m),
          "lidar model: '" + model + "' is not one of auto, VLP-16, VLP-32C, HDL-32E");
  Require(leap_seconds >= 0 && leap_seconds <= 100,
          "lidar leap_seconds: " + std::to_string(leap_seconds) + " is outside 0..100 s");
  Require(min_range_m >= 0.0, "lidar min_range_m: must be >= 0 m");
  Require(max_range_m > min_range_m, "lidar max_range_m: must be greater than min_range_m");
}

std::unique_ptr<LidarReader> OpenLidarReader(const std::string& path,
                                             const LidarReaderOptions& options) {
  options.Check();
  if (options.format == "pcd-sweeps") return OpenPcdSweepsReader(path, options);
  if (options.format == "ros1-bag" || options.format == "ros2-bag")
    return OpenRosBagLidarReader(path, options);
  return std::make_unique<VelodynePcapLidarReader>(path, options);
}

}  // namespace boresight

#include "core/lidar/ros_bag_readers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/lidar/point_fields.h"
#include "core/lidar/ros_bag_source.h"
#include "core/lidar/ros_messages.h"
#include "core/lidar/velodyne_decoder.h"
#include "core/util/error.h"

namespace boresight {
namespace {

const std::string kPointCloud2 = "sensor_msgs/PointCloud2";
const std::string kVelodyneScan = "velodyne_msgs/VelodyneScan";

double StampSeconds(const RosTime& stamp) { return stamp.sec + stamp.nsec * 1e-9; }

class RosBagLidarReader : public LidarReader {
 public:
  RosBagLidarReader(const std::string& path, const LidarReaderOptions& options)
      : options_(options), bag_(OpenRosBag(path, options.format)) {
    options.Check();
    ParseTimeSystem(options.time_system, &time_system_);
    const RosBagTopic& topic =
        ChooseRosTopic(*bag_, options.topic, {kPointCloud2, kVelodyneScan}, "LiDAR", "lidar.topic");
    topic_ = topic.topic;
    type_ = RosTypeWithoutMsg(topic.type);
    wire_ = bag_->wire();
    messages_ = topic.messages;
    if (type_ == kVelodyneScan && time_system_ != TimeSystem::kUnix) {
      throw Error(FileErrorMessage(path, "topic " + topic_ +
                                             ": velodyne_msgs/VelodyneScan needs Unix stamps "
                                             "(lidar.time_system: unix) to place the packets' "
                                             "hour"));
    }
    bag_->Select({topic_});
    stats_.sensor_model = type_ == kVelodyneScan ? "Velodyne" : "PointCloud2";
    stats_.data_unit = "messages of " + topic_ + " (" + type_ + ")";
    stats_.time_source =
        type_ == kVelodyneScan ? "packet us past the hour + ROS stamps" : "per-point field";
  }

  bool ReadBatch(LidarPoints* batch) override {
    batch->clear();
    while (batch->empty() && bag_->Next(&message_)) {
      ++stats_.data_packets;
      try {
        if (type_ == kVelodyneScan) {
          ReadScan(batch);
        } else {
          ReadCloud(batch);
        }
      } catch (const RosDecodeError& e) {
        Fail(std::string("does not decode as ") + type_ + ": " + e.what());
      }
      const auto by_time = [](const LidarPoint& a, const LidarPoint& b) {
        return a.time_gps_sow < b.time_gps_sow;
      };
      if (!std::is_sorted(batch->begin(), batch->end(), by_time)) {
        std::stable_sort(batch->begin(), batch->end(), by_time);
      }
    }
    stats_.bytes_read = static_cast<std::uint64_t>(FractionRead() * bag_->file_bytes());
    if (!batch->empty()) {
      if (stats_.points == 0) stats_.first_time_gps_sow = batch->front().time_gps_sow;
      stats_.first_time_gps_sow = std::min(stats_.first_time_gps_sow, batch->front().time_gps_sow);
      stats_.last_time_gps_sow = std::max(stats_.last_time_gps_sow, batch->back().time_gps_sow);
      stats_.points += batch->size();
    }
    return !batch->empty();
  }

  double FractionRead() const override { return bag_->FractionRead(); }
  const LidarReadStats& stats() const override { return stats_; }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw Error(FileErrorMessage(bag_->path(), "topic " + topic_ + ", message " +
                                                   std::to_string(stats_.data_packets) + " of " +
                                                   std::to_string(messages_) + ": " + problem));
  }

  bool InRange(const Eigen::Vector3d& p) const {
    if (!p.allFinite()) return false;
    const double r = p.norm();
    return r >= options_.min_range_m && r <= options_.max_range_m;
  }

  void ReadScan(LidarPoints* batch) {
    const RosVelodyneScan scan = DecodeVelodyneScan(message_.bytes, wire_);
    for (std::size_t i = 0; i < scan.packets.size(); ++i) {
      const std::uint8_t* payload = scan.packets[i].data;
      if (!have_model_) ChooseModel(payload[kVelodyneProductIdOffset]);
      DecodeVelodyneDataPacket(
          payload, model_, calibration_, decoder_options_, StampSeconds(scan.packets[i].stamp),
          bag_->path() + " (topic " + topic_ + ", message " + std::to_string(stats_.data_packets) +
              ", packet " + std::to_string(i) + ")",
          0, &packet_);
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
    }
  }

  void ChooseModel(std::uint8_t product) {
    VelodyneModel option_model = VelodyneModel::kVlp16;
    VelodyneModelFromString(options_.model, &option_model);
    if (product == kProductIdVlp16) {
      model_ = VelodyneModel::kVlp16;
    } else if (product == kProductIdVlp32c) {
      model_ = VelodyneModel::kVlp32c;
    } else if (product == kProductIdHdl32e) {
      model_ = option_model == VelodyneModel::kVlp32c ? VelodyneModel::kHdl32e : option_model;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "0x%02x", product);
      Fail(std::string("unknown Velodyne product id ") + hex +
           " (supported: 0x21 HDL-32E / early VLP-16, 0x22 VLP-16, 0x28 VLP-32C)");
    }
    decoder_options_.model = ToString(model_);
    decoder_options_.leap_seconds = options_.leap_seconds;
    if (!options_.calibration_xml.empty()) {
      calibration_ = VelodyneCalibration::FromXmlFile(options_.calibration_xml);
      if (static_cast<int>(calibration_.lasers.size()) < NumLasers(model_)) {
        throw Error(FileErrorMessage(options_.calibration_xml,
                                     "has " + std::to_string(calibration_.lasers.size()) +
                                         " lasers, the " + ToString(model_) + " needs " +
                                         std::to_string(NumLasers(model_))));
      }
    } else {
      calibration_ = VelodyneCalibration::Default(model_);
    }
    have_model_ = true;
    stats_.sensor_model = ToString(model_);
    stats_.notes = "model " + ToString(model_) + " from the first packet's product id";
  }

  void ReadCloud(LidarPoints* batch) {
    const RosPointCloud2 cloud = DecodePointCloud2(message_.bytes, wire_);
    if (cloud.is_bigendian) Fail("big-endian PointCloud2 is not supported");
    const std::vector<PointField>& fields = cloud.fields;
    int xyz[3];
    for (int k = 0; k < 3; ++k) {
      const char* axis = k == 0 ? "x" : k == 1 ? "y" : "z";
      xyz[k] = FindField(fields, axis);
      if (xyz[k] < 0 || !IsFloating(fields[xyz[k]].type)) {
        Fail(std::string("the cloud has no float field '") + axis + "' (it has " +
             DescribeFields(fields) + ")");
      }
    }
    PointTimeField time;
    std::string problem;
    if (!FindPointTimeField(fields, options_.time_field, &time, &problem)) Fail(problem);
    for (const PointField& f : fields) {
      if (f.offset + static_cast<std::uint64_t>(ScalarSize(f.type)) * f.count > cloud.point_step) {
        Fail("field '" + f.name + "' lies outside the point_step of " +
             std::to_string(cloud.point_step) + " bytes");
      }
    }
    if (static_cast<std::uint64_t>(cloud.point_step) * cloud.width > cloud.row_step ||
        static_cast<std::uint64_t>(cloud.row_step) * cloud.height > cloud.data.size()) {
      Fail("width " + std::to_string(cloud.width) + " x height " + std::to_string(cloud.height) +
           " points of " + std::to_string(cloud.point_step) + " bytes (rows of " +
           std::to_string(cloud.row_step) + ") do not fit in its " +
           std::to_string(cloud.data.size()) + " data bytes");
    }
    if (stats_.notes.empty()) {
      stats_.notes = "time field " + time.description +
                     (time.relative ? " + the header stamp" : "") + ", " + ToString(time_system_) +
                     " time";
    }
    const int intensity = FindField(fields, "intensity") >= 0 ? FindField(fields, "intensity")
                                                              : FindField(fields, "reflectivity");
    int ring = FindField(fields, "ring");
    if (ring < 0) ring = FindField(fields, "laser_id");
    if (ring < 0) ring = FindField(fields, "line");
    // Relative times: added to the stamp's own GPS second of week (from its integer
    // nanoseconds), so that the sum keeps the relative time's precision.
    const double stamp_sow = GpsSecondsOfWeekFromNanoseconds(cloud.header.stamp.Nanoseconds(),
                                                             time_system_, options_.leap_seconds);
    const double stamp_s = StampSeconds(cloud.header.stamp);
    auto value = [&](const std::uint8_t* point, int f) {
      return ReadScalar(point + fields[static_cast<std::size_t>(f)].offset,
                        fields[static_cast<std::size_t>(f)].type);
    };
    for (std::uint32_t row = 0; row < cloud.height; ++row) {
      for (std::uint32_t col = 0; col < cloud.width; ++col) {
        const std::uint8_t* point = cloud.data.data() +
                                    static_cast<std::size_t>(row) * cloud.row_step +
                                    static_cast<std::size_t>(col) * cloud.point_step;
        const Eigen::Vector3d p(value(point, xyz[0]), value(point, xyz[1]), value(point, xyz[2]));
        if (!InRange(p)) continue;
        const double raw = value(point, time.field);
        if (!std::isfinite(raw)) Fail("a point has a non-finite time (" + time.description + ")");
        double t = raw * time.scale_to_s;
        if (!time.relative && time.scale_to_s == 1.0 && std::fabs(t) > 1e15) t *= 1e-9;  // ns
        const double absolute = time.relative ? stamp_s + t : t;
        if (time_system_ == TimeSystem::kUnix && !(absolute > 1.0e8)) {
          Fail("point time " + std::to_string(absolute) + " s from " + time.description +
               " is not a Unix time; if the bag holds GPS seconds of week set "
               "lidar.time_system: gps-sow");
        }
        LidarPoint lp;
        lp.time_gps_sow = time.relative ? stamp_sow + t
                                        : GpsSecondsOfWeek(t, time_system_, options_.leap_seconds);
        lp.point_in_lidar_m = p.cast<float>();
        if (intensity >= 0) {
          const double v = value(point, intensity);
          lp.intensity = static_cast<std::uint8_t>(
              std::isfinite(v) ? std::lround(std::clamp(v, 0.0, 255.0)) : 0);
        }
        if (ring >= 0) {
          const double v = value(point, ring);
          lp.laser_id = static_cast<std::uint8_t>(
              std::isfinite(v) ? std::lround(std::clamp(v, 0.0, 255.0)) : 0);
        }
        batch->push_back(lp);
      }
    }
  }

  LidarReaderOptions options_;
  TimeSystem time_system_ = TimeSystem::kUnix;
  std::unique_ptr<RosBagSource> bag_;
  RosWire wire_ = RosWire::kRos1;
  std::string topic_, type_;
  std::uint64_t messages_ = 0;
  RosBagMessage message_;
  bool have_model_ = false;
  VelodyneModel model_ = VelodyneModel::kVlp16;
  VelodyneCalibration calibration_;
  VelodyneDecoderOptions decoder_options_;
  VelodynePacket packet_;
  LidarReadStats stats_;
};

}  // namespace

std::unique_ptr<LidarReader> OpenRosBagLidarReader(const std::string& path,
                                                   const LidarReaderOptions& options) {
  return std::make_unique<RosBagLidarReader>(path, options);
}

}  // namespace boresight

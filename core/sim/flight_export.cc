#include "core/sim/flight_export.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/flight/flight.h"
#include "core/lidar/pcap_stream.h"
#include "core/lidar/pcd_sweeps.h"
#include "core/lidar/ros2_bag.h"
#include "core/lidar/ros_bag.h"
#include "core/lidar/ros_messages.h"
#include "core/lidar/velodyne_packet.h"
#include "core/nav/pose_text.h"
#include "core/util/error.h"

namespace boresight {
namespace fs = std::filesystem;
namespace {

// The reader options that return every point the recording holds.
LidarReaderOptions AllPoints(const FlightManifest& manifest) {
  LoadFlightOptions load;
  load.min_range_m = 0.0;
  load.max_range_m = 1.0e9;
  load.keep_second_returns = true;
  return LidarReaderOptionsFor(manifest, load);
}

// Unix nanoseconds of a GPS second of week (whole seconds apart, so nothing is lost).
std::int64_t UnixNanoseconds(double time_gps_sow, int gps_week, int leap_seconds) {
  const std::int64_t week_start_s =
      static_cast<std::int64_t>(gps_week) * 604800 + 315964800 - leap_seconds;
  return week_start_s * 1000000000 + std::llround(time_gps_sow * 1e9);
}

void PrepareOut(const FlightManifest& source, const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (fs::equivalent(fs::path(out_dir), fs::path(source.manifest_path).parent_path(), ec)) {
    throw Error(FileErrorMessage(out_dir,
                                 "flight export: the output folder must not be the "
                                 "source flight's folder"));
  }
}

// Every point of `reader` handed to `write_sweep(sweep)` in sweeps of `sweep_s` seconds (by
// the points' times), with progress as `stage`; `sweep` is the caller's buffer, emptied after
// each call.
template <typename WriteSweep>
void ForEachSweep(LidarReader* reader, double sweep_s, ProgressSink* progress, const char* stage,
                  LidarPoints* sweep, WriteSweep write_sweep) {
  LidarPoints batch;
  double sweep_start = 0.0;
  auto flush = [&] {
    if (sweep->empty()) return;
    write_sweep(*sweep);
    sweep->clear();
  };
  while (reader->ReadBatch(&batch)) {
    if (progress != nullptr) {
      if (progress->IsCancelRequested()) throw Cancelled{};
      progress->Update(stage, reader->FractionRead());
    }
    for (const LidarPoint& p : batch) {
      if (sweep->empty()) sweep_start = p.time_gps_sow;
      if (p.time_gps_sow >= sweep_start + sweep_s) {
        flush();
        sweep_start = p.time_gps_sow;
      }
      sweep->push_back(p);
    }
  }
  flush();
}

}  // namespace

FlightExportSummary ExportFlightAsRosBag(const std::string& manifest_path,
                                         const std::string& out_dir,
                                         const RosBagExportOptions& options,
                                         ProgressSink* progress) {
  Require(options.sweep_s > 0.0 && options.sweep_s <= 10.0,
          "flight export: sweep_s must be within (0, 10] s");
  const FlightManifest source = LoadFlightManifest(manifest_path);
  if (options.velodyne_scan && source.lidar.format != "velodyne-pcap") {
    throw Error(FileErrorMessage(manifest_path,
                                 "flight export: VelodyneScan messages need a "
                                 "velodyne-pcap source"));
  }
  PrepareOut(source, out_dir);
  FlightExportSummary summary;
  const fs::path out = fs::absolute(out_dir);
  summary.lidar_path = summary.trajectory_path =
      (out / (options.ros2 ? "flight_bag" : "flight.bag")).string();
  summary.manifest_path = (out / "flight.yaml").string();
  const int leap = source.leap_seconds;
  std::unique_ptr<RosBagWriter> bag1;
  std::unique_ptr<Ros2BagWriter> bag2;
  if (options.ros2) {
    bag2 = std::make_unique<Ros2BagWriter>(summary.lidar_path);
  } else {
    bag1 = std::make_unique<RosBagWriter>(summary.lidar_path);
  }
  const RosWire wire = options.ros2 ? RosWire::kCdrLittleEndian : RosWire::kRos1;
  auto write = [&](const std::string& topic, std::int64_t ns, const RosMessageType& type,
                   const std::vector<std::uint8_t>& bytes) {
    if (bag2) {
      bag2->Write(topic, ns, type.ros2_name, bytes);
    } else {
      bag1->Write(topic, ns, type.name, type.md5, type.definition, bytes);
    }
  };

  // Trajectory.
  const Trajectory trajectory = LoadTrajectory(source.trajectory, TrajectoryOptionsFor({}));
  const RosMessageType& pose_type = options.tf ? RosTfMessageType() : RosOdometryType();
  const std::string pose_topic = options.tf ? "/tf" : "/odom";
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    RosStampedPose pose;
    const std::int64_t ns = UnixNanoseconds(trajectory.time(i), options.gps_week, leap);
    pose.header.seq = static_cast<std::uint32_t>(i);
    pose.header.stamp = RosTime::FromNanoseconds(ns);
    pose.header.frame_id = options.tf ? "map" : "odom";
    pose.child_frame_id = "base_link";
    pose.position = trajectory.local_from_body(i).translation;
    pose.orientation = Eigen::Quaterniond(trajectory.local_from_body(i).rotation);
    const std::vector<std::uint8_t> bytes =
        options.tf ? EncodeTfMessage({pose}, wire) : EncodeOdometry(pose, wire);
    write(pose_topic, ns, pose_type, bytes);
  }
  summary.trajectory_records = trajectory.size();

  // LiDAR.
  std::string lidar_topic;
  if (options.velodyne_scan) {
    lidar_topic = "/velodyne_packets";
    const RosMessageType& type = RosVelodyneScanType();
    PcapStream pcap(source.lidar.path);
    PcapRecord record;
    UdpDatagram udp;
    std::vector<std::vector<std::uint8_t>> packets;
    std::vector<RosTime> stamps;
    std::int64_t scan_start_ns = 0;
    std::uint32_t seq = 0;
    auto flush = [&] {
      if (packets.empty()) return;
      RosHeader header;
      header.seq = seq++;
      header.stamp = stamps.front();
      header.frame_id = "velodyne";
      const std::int64_t ns = stamps.back().Nanoseconds();
      write(lidar_topic, ns, type, EncodeVelodyneScan(header, stamps, packets, wire));
      summary.points += packets.size();  // packets, for VelodyneScan
      ++summary.sweeps;
      packets.clear();
      stamps.clear();
    };
    while (pcap.Next(&record, kVelodyneDataPort)) {
      if (record.data == nullptr) continue;  // not to the data port
      if (!ExtractUdp(pcap.link_type(), record.data, record.captured_bytes, &udp)) continue;
      if (udp.size != kVelodyneDataPacketBytes) continue;
      const std::int64_t ns = static_cast<std::int64_t>(record.time_s) * 1000000000 +
                              record.time_subsec * (pcap.nanosecond() ? 1 : 1000);
      if (packets.empty()) scan_start_ns = ns;
      if (ns >= scan_start_ns + static_cast<std::int64_t>(options.sweep_s * 1e9)) {
        flush();
        scan_start_ns = ns;
      }
      packets.emplace_back(udp.payload, udp.payload + udp.size);
      stamps.push_back(RosTime::FromNanoseconds(ns));
      if (progress != nullptr && progress->IsCancelRequested()) throw Cancelled{};
    }
    flush();
  } else {
    lidar_topic = "/points";
    const RosMessageType& type = RosPointCloud2Type();
    std::unique_ptr<LidarReader> reader = OpenLidarReader(source.lidar.path, AllPoints(source));
    LidarPoints buffer;
    std::uint32_t seq = 0;
    auto write_sweep = [&](const LidarPoints& sweep) {
      RosPointCloud2 cloud;
      const std::int64_t stamp_ns =
          UnixNanoseconds(sweep.front().time_gps_sow, options.gps_week, leap);
      cloud.header.seq = seq++;
      cloud.header.stamp = RosTime::FromNanoseconds(stamp_ns);
      cloud.header.frame_id = "velodyne";
      cloud.fields = {
          {"x", ScalarType::kFloat32, 0, 1},    {"y", ScalarType::kFloat32, 4, 1},
          {"z", ScalarType::kFloat32, 8, 1},    {"intensity", ScalarType::kFloat32, 12, 1},
          {"ring", ScalarType::kUint16, 16, 1}, {"time", ScalarType::kFloat32, 18, 1}};
      cloud.point_step = 22;
      cloud.width = static_cast<std::uint32_t>(sweep.size());
      cloud.height = 1;
      cloud.row_step = cloud.point_step * cloud.width;
      cloud.data.resize(cloud.row_step);
      // The stamp's own GPS second of week, from the integer nanoseconds.
      const double stamp_sow = GpsSecondsOfWeekFromNanoseconds(stamp_ns, TimeSystem::kUnix, leap);
      for (std::size_t i = 0; i < sweep.size(); ++i) {
        std::uint8_t* r = cloud.data.data() + i * cloud.point_step;
        for (int k = 0; k < 3; ++k) {
          WriteScalar(sweep[i].point_in_lidar_m[k], ScalarType::kFloat32, r + 4 * k);
        }
        WriteScalar(sweep[i].intensity, ScalarType::kFloat32, r + 12);
        WriteScalar(sweep[i].laser_id, ScalarType::kUint16, r + 16);
        WriteScalar(sweep[i].time_gps_sow - stamp_sow, ScalarType::kFloat32, r + 18);
      }
      const std::int64_t record_ns =
          UnixNanoseconds(sweep.back().time_gps_sow, options.gps_week, leap);
      write(lidar_topic, record_ns, type, EncodePointCloud2(cloud, wire));
      summary.points += sweep.size();
      ++summary.sweeps;
    };
    ForEachSweep(reader.get(), options.sweep_s, progress, "writing the ROS bag", &buffer,
                 write_sweep);
  }
  if (bag2) bag2->Close();
  if (bag1) bag1->Close();

  FlightManifest manifest = source;
  const std::string format = options.ros2 ? "ros2-bag" : "ros1-bag";
  manifest.name = source.name + (options.ros2 ? " (ROS 2 bag)" : " (ROS 1 bag)");
  manifest.manifest_path = summary.manifest_path;
  manifest.lidar.path = summary.lidar_path;
  manifest.lidar.format = format;
  manifest.lidar.topic = lidar_topic;
  manifest.lidar.time_system = "unix";
  if (!options.velodyne_scan) manifest.lidar.calibration_xml.clear();
  manifest.trajectory.path = summary.trajectory_path;
  manifest.trajectory.format = format;
  manifest.trajectory.topic = pose_topic;
  if (options.tf) {
    manifest.trajectory.parent_frame = "map";
    manifest.trajectory.child_frame = "base_link";
  }
  manifest.trajectory.has_origin = true;
  manifest.trajectory.origin_latitude_deg = RadToDeg(trajectory.frame().origin().latitude_rad);
  manifest.trajectory.origin_longitude_deg = RadToDeg(trajectory.frame().origin().longitude_rad);
  manifest.trajectory.origin_height_m = trajectory.frame().origin().height_m;
  manifest.trajectory.time_system = "unix";
  SaveFlightManifest(manifest, summary.manifest_path);
  return summary;
}

FlightExportSummary ExportFlightAsPcdSweeps(const std::string& manifest_path,
                                            const std::string& out_dir,
                                            const FlightExportOptions& options,
                                            ProgressSink* progress) {
  Require(options.sweep_s > 0.0 && options.sweep_s <= 10.0,
          "flight export: sweep_s must be within (0, 10] s");
  const FlightManifest source = LoadFlightManifest(manifest_path);
  PrepareOut(source, out_dir);
  std::error_code ec;
  FlightExportSummary summary;
  const fs::path out = fs::absolute(out_dir);
  summary.lidar_path = (out / "sweeps").string();
  summary.trajectory_path = (out / "trajectory.txt").string();
  summary.manifest_path = (out / "flight.yaml").string();
  fs::create_directories(summary.lidar_path, ec);
  if (ec) throw Error(FileErrorMessage(summary.lidar_path, "cannot create: " + ec.message()));

  // Trajectory: the poses in the frame LoadFlight would use (its default origin).
  const Trajectory trajectory = LoadTrajectory(source.trajectory, TrajectoryOptionsFor({}));
  WritePoseText(summary.trajectory_path, trajectory, options.time_system, options.gps_week,
                source.leap_seconds);
  summary.trajectory_records = trajectory.size();

  // LiDAR: every point, cut into sweeps by time.
  std::unique_ptr<LidarReader> reader = OpenLidarReader(source.lidar.path, AllPoints(source));
  const double week_start_unix_s = static_cast<double>(
      static_cast<std::int64_t>(options.gps_week) * 604800 + 315964800 - source.leap_seconds);
  LidarPoints buffer;
  auto write_sweep = [&](const LidarPoints& sweep) {
    char name[64];
    const double stamp = options.time_system == TimeSystem::kUnix
                             ? week_start_unix_s + sweep.front().time_gps_sow
                             : sweep.front().time_gps_sow;
    std::snprintf(name, sizeof(name), "%020.9f.pcd", stamp);  // equal lengths sort by time
    WritePcdSweep((fs::path(summary.lidar_path) / name).string(), sweep, options.pcd_data,
                  options.time_system, source.leap_seconds, options.gps_week);
    summary.points += sweep.size();
    ++summary.sweeps;
  };
  ForEachSweep(reader.get(), options.sweep_s, progress, "writing PCD sweeps", &buffer, write_sweep);

  FlightManifest manifest = source;
  manifest.name = source.name + " (PCD sweeps + pose text)";
  manifest.manifest_path = summary.manifest_path;
  manifest.lidar.path = summary.lidar_path;
  manifest.lidar.format = "pcd-sweeps";
  manifest.lidar.calibration_xml.clear();
  manifest.lidar.time_field = "timestamp";
  manifest.lidar.time_system = ToString(options.time_system);
  manifest.trajectory.path = summary.trajectory_path;
  manifest.trajectory.format = "pose-text";
  manifest.trajectory.has_origin = true;
  manifest.trajectory.origin_latitude_deg = RadToDeg(trajectory.frame().origin().latitude_rad);
  manifest.trajectory.origin_longitude_deg = RadToDeg(trajectory.frame().origin().longitude_rad);
  manifest.trajectory.origin_height_m = trajectory.frame().origin().height_m;
  manifest.trajectory.time_system = ToString(options.time_system);
  SaveFlightManifest(manifest, summary.manifest_path);
  return summary;
}

}  // namespace boresight

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "app/cli/commands.h"
#include "core/lidar/lidar_reader.h"
#include "core/lidar/pcd.h"
#include "core/lidar/ros2_bag.h"
#include "core/lidar/ros_bag.h"
#include "core/util/error.h"

namespace boresight::cli {
namespace {

bool StartsWith(const std::string& path, const std::string& magic) {
  std::ifstream in(path, std::ios::binary);
  std::string head(magic.size(), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  return in && head == magic;
}

// A PCD file or a folder of them: the first file's fields, then every sweep's points and times.
void DescribePcd(const std::string& path) {
  namespace fs = std::filesystem;
  std::string first = path;
  if (fs::is_directory(path)) {
    first.clear();
    for (const auto& entry : fs::directory_iterator(path)) {
      if (entry.path().extension() == ".pcd" && (first.empty() || entry.path().string() < first)) {
        first = entry.path().string();
      }
    }
    if (first.empty()) throw Error(FileErrorMessage(path, "the folder holds no .pcd files"));
  }
  const PcdHeader header = ReadPcd(first).header;
  std::cout << first << ": PCD " << header.version << ", " << ToString(header.data) << ", "
            << header.points << " points, fields " << DescribeFields(header.fields) << "\n";
  LidarReaderOptions options;
  options.format = "pcd-sweeps";
  options.min_range_m = 0.0;
  options.max_range_m = 1e9;
  std::unique_ptr<LidarReader> reader = OpenLidarReader(path, options);
  LidarPoints batch;
  while (reader->ReadBatch(&batch)) {
  }
  std::cout << reader->stats().BriefReport() << "\n";
}

// Every point of a bag's LiDAR topic through the LiDAR reader, timed.
void ReadBagLidar(const std::string& path, const std::string& format, const std::string& topic) {
  LidarReaderOptions options;
  options.format = format;
  options.topic = topic;
  options.min_range_m = 0.0;
  options.max_range_m = 1e9;
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<LidarReader> reader = OpenLidarReader(path, options);
  LidarPoints batch;
  while (reader->ReadBatch(&batch)) {
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << reader->stats().BriefReport() << "\n";
  std::printf("read in %.2f s: %.3g points/s\n", seconds,
              static_cast<double>(reader->stats().points) / std::max(seconds, 1e-9));
}

}  // namespace

void AddInfoCommand(CLI::App& app, int* exit_code) {
  auto* sub = app.add_subcommand(
      "info",
      "Describe a recording: a ROS 1 or ROS 2 bag's topics, types, message counts and time "
      "spans; "
      "a PCD file's or sweep folder's fields, points and time span");
  auto path = std::make_shared<std::string>();
  sub->add_option(
         "FILE", *path,
         "A .bag file, a ROS 2 bag folder or .db3 file, a .pcd file or a folder of .pcd sweeps")
      ->required();
  auto read = std::make_shared<bool>(false);
  auto topic = std::make_shared<std::string>();
  sub->add_flag("--read", *read,
                "Bags: also read every point of the LiDAR topic (as calibrate does) and report "
                "the points, their time span and the reading speed");
  sub->add_option("--topic", *topic, "With --read: the LiDAR topic (default: the bag's only one)");
  sub->callback([path, read, topic, exit_code] {
    try {
      if (StartsWith(*path, "#ROSBAG V")) {
        {
          const RosBagReader bag(*path);
          std::cout << DescribeRosBag(bag);
        }
        if (*read) ReadBagLidar(*path, "ros1-bag", *topic);
      } else if (LooksLikeRos2Bag(*path)) {
        const Ros2BagReader bag(*path);
        std::cout << DescribeRosBag(bag);
        if (bag.db3_files().size() > 1) {
          std::cout << "  " << bag.db3_files().size() << " .db3 files\n";
        }
        if (*read) ReadBagLidar(*path, "ros2-bag", *topic);
      } else if (std::filesystem::is_directory(*path) ||
                 std::filesystem::path(*path).extension() == ".pcd") {
        DescribePcd(*path);
      } else {
        throw Error(FileErrorMessage(*path,
                                     "neither a ROS 1 bag (#ROSBAG V2.0), a ROS 2 bag "
                                     "(folder or .db3) nor a .pcd file or folder"));
      }
      *exit_code = 0;
    } catch (const Error& e) {
      std::cerr << "boresight info: error: " << e.what() << "\n";
      *exit_code = 1;
    }
  });
}

}  // namespace boresight::cli

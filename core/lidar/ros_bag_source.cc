#include "core/lidar/ros_bag_source.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/lidar/ros2_bag.h"
#include "core/lidar/ros_bag.h"
#include "core/util/error.h"

namespace boresight {
namespace fs = std::filesystem;

std::unique_ptr<RosBagSource> OpenRosBag(const std::string& path, const std::string& format) {
  if (format == "ros1-bag") return std::make_unique<RosBagReader>(path);
  if (format == "ros2-bag") return std::make_unique<Ros2BagReader>(path);
  throw Error(FileErrorMessage(path, "'" + format + "' is not a bag format (ros1-bag, ros2-bag)"));
}

bool LooksLikeRos2Bag(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (fs::is_regular_file(fs::path(path) / "metadata.yaml", ec)) return true;
    for (const fs::directory_entry& e : fs::directory_iterator(path, ec)) {
      if (e.path().extension() == ".db3") return true;
    }
    return false;
  }
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return false;
  char magic[16] = {};
  const bool sqlite = std::fread(magic, 1, sizeof(magic), file) == sizeof(magic) &&
                      std::memcmp(magic, "SQLite format 3", 16) == 0;
  std::fclose(file);
  return sqlite || fs::path(path).extension() == ".db3";
}

std::string RosTopicList(const RosBagSource& bag) {
  std::string list;
  for (const RosBagTopic& t : bag.topics()) {
    list += (list.empty() ? "" : ", ") + t.topic + " (" + t.type + ")";
  }
  return list.empty() ? "no topics" : list;
}

const RosBagTopic& ChooseRosTopic(const RosBagSource& bag, const std::string& wanted,
                                  const std::vector<std::string>& types, const std::string& what,
                                  const std::string& key) {
  std::string type_list;
  for (const std::string& t : types) type_list += (type_list.empty() ? "" : ", ") + t;
  auto is_one_of = [&](const RosBagTopic& t) {
    return std::find(types.begin(), types.end(), RosTypeWithoutMsg(t.type)) != types.end();
  };
  if (!wanted.empty()) {
    for (const RosBagTopic& t : bag.topics()) {
      if (t.topic != wanted) continue;
      if (!is_one_of(t)) {
        throw Error(FileErrorMessage(bag.path(), "topic " + wanted + " is " + t.type + ", not a " +
                                                     what + " (" + type_list + ")"));
      }
      return t;
    }
    throw Error(FileErrorMessage(
        bag.path(), "no topic " + wanted + " (" + key + "); the bag has: " + RosTopicList(bag)));
  }
  const RosBagTopic* found = nullptr;
  std::string candidates;
  for (const RosBagTopic& t : bag.topics()) {
    if (!is_one_of(t)) continue;
    candidates += (candidates.empty() ? "" : ", ") + t.topic;
    if (found != nullptr) {
      throw Error(FileErrorMessage(
          bag.path(), "several " + what + " topics (" + candidates + "...): name one with " + key));
    }
    found = &t;
  }
  if (found == nullptr) {
    throw Error(FileErrorMessage(bag.path(), "no " + what + " topic (" + type_list +
                                                 "); the bag has: " + RosTopicList(bag)));
  }
  return *found;
}

std::string DescribeRosBag(const RosBagSource& bag) {
  std::ostringstream out;
  std::uint64_t messages = 0;
  for (const RosBagTopic& t : bag.topics()) messages += t.messages;
  out << bag.path() << ": " << bag.kind() << ", " << bag.file_bytes() << " bytes, "
      << bag.topics().size() << " topics, " << messages << " messages\n";
  char line[512];
  std::snprintf(line, sizeof(line), "  %-32s %-32s %10s  %-20s %-20s %9s\n", "topic", "type",
                "messages", "first (Unix s)", "last (Unix s)", "span s");
  out << line;
  for (const RosBagTopic& t : bag.topics()) {
    std::snprintf(line, sizeof(line), "  %-32s %-32s %10llu  %-20.6f %-20.6f %9.3f\n",
                  t.topic.c_str(), t.type.c_str(), static_cast<unsigned long long>(t.messages),
                  t.first_time_unix_s, t.last_time_unix_s,
                  t.last_time_unix_s - t.first_time_unix_s);
    out << line;
  }
  return out.str();
}

}  // namespace boresight

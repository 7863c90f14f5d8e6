// ReadRosBagPoses (core/lidar/ros_bag_readers.h): a trajectory from a ROS 1 or ROS 2 bag.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "core/lidar/ros_bag_readers.h"
#include "core/lidar/ros_bag_source.h"
#include "core/lidar/ros_messages.h"
#include "core/util/error.h"

namespace boresight {
namespace {

const std::string kOdometry = "nav_msgs/Odometry";
const std::string kPoseStamped = "geometry_msgs/PoseStamped";
const std::string kTransformStamped = "geometry_msgs/TransformStamped";
const std::string kTfMessage = "tf2_msgs/TFMessage";
const std::string kNavSatFix = "sensor_msgs/NavSatFix";
const std::string kImu = "sensor_msgs/Imu";

using FailFunction = std::function<void(const std::string&)>;

double StampGpsSow(const RosTime& stamp, const RosPoseOptions& options) {
  if (options.time_system == TimeSystem::kUnix) {
    return GpsSecondsOfWeekFromNanoseconds(stamp.Nanoseconds(), TimeSystem::kUnix,
                                           options.leap_seconds);
  }
  return stamp.sec + stamp.nsec * 1e-9;
}

// Sorts by time and keeps the first of repeated times.
template <typename T>
void SortUnique(std::vector<T>* items, const std::function<double(const T&)>& time) {
  std::stable_sort(items->begin(), items->end(),
                   [&](const T& a, const T& b) { return time(a) < time(b); });
  std::vector<T> unique;
  unique.reserve(items->size());
  for (const T& item : *items) {
    if (!unique.empty() && time(item) <= time(unique.back())) continue;
    unique.push_back(item);
  }
  items->swap(unique);
}

void CheckGaps(const std::vector<double>& times, double max_gap_s, const char* what,
               const FailFunction& fail) {
  if (times.size() < 2) fail(std::string("fewer than two distinct ") + what + " stamps");
  std::size_t gaps = 0;
  double longest = 0.0, longest_at = 0.0;
  for (std::size_t i = 1; i < times.size(); ++i) {
    const double dt = times[i] - times[i - 1];
    if (dt > max_gap_s) {
      ++gaps;
      if (dt > longest) {
        longest = dt;
        longest_at = times[i - 1];
      }
    }
  }
  if (gaps > 0) {
    char text[256];
    std::snprintf(text, sizeof(text),
                  "%zu gaps longer than %.3f s between %s (the longest %.3f s after GPS second "
                  "of week %.3f): dropped messages cannot be interpolated across",
                  gaps, max_gap_s, what, longest, longest_at);
    fail(text);
  }
}

bool UnitQuaternion(const Eigen::Quaterniond& q) {
  return q.coeffs().allFinite() && std::fabs(q.norm() - 1.0) < 1e-3;
}

// NavSatFix positions interpolated to the Imu orientations' stamps.
std::vector<StampedPose> ReadNavSatFixPoses(RosBagSource& bag, const RosBagTopic& fix_topic,
                                            const RosPoseOptions& options,
                                            std::string* topic_used) {
  auto fail_fix = [&](const std::string& problem) {
    throw Error(FileErrorMessage(
        bag.path(), "topic " + fix_topic.topic + " (" + fix_topic.type + "): " + problem));
  };
  const RosBagTopic& imu_topic =
      ChooseRosTopic(bag, options.orientation_topic, {kImu}, "trajectory orientation",
                     "trajectory.orientation_topic");
  auto fail_imu = [&](const std::string& problem) {
    throw Error(FileErrorMessage(
        bag.path(), "topic " + imu_topic.topic + " (" + imu_topic.type + "): " + problem));
  };
  if (options.frame == nullptr) fail_fix("NavSatFix positions need the local frame's origin");
  if (topic_used != nullptr) *topic_used = fix_topic.topic + " + " + imu_topic.topic;
  bag.Select({fix_topic.topic, imu_topic.topic});
  struct Fix {
    double time;
    Geodetic position;
  };
  struct Attitude {
    double time;
    Eigen::Quaterniond enu_from_body;
  };
  std::vector<Fix> fixes;
  std::vector<Attitude> attitudes;
  std::uint64_t fix_index = 0, imu_index = 0, no_fix = 0;
  RosBagMessage message;
  while (bag.Next(&message)) {
    if (message.topic == fix_topic.topic) {
      ++fix_index;
      RosNavSatFix fix;
      try {
        fix = DecodeNavSatFix(message.bytes, bag.wire());
      } catch (const RosDecodeError& e) {
        fail_fix("message " + std::to_string(fix_index) + " does not decode: " + e.what());
      }
      if (fix.status < 0) {
        ++no_fix;
        continue;
      }
      if (!std::isfinite(fix.latitude_deg) || !std::isfinite(fix.longitude_deg) ||
          !std::isfinite(fix.altitude_m) || std::fabs(fix.latitude_deg) > 90.0 ||
          std::fabs(fix.longitude_deg) > 360.0) {
        fail_fix("message " + std::to_string(fix_index) + ": latitude " +
                 std::to_string(fix.latitude_deg) + ", longitude " +
                 std::to_string(fix.longitude_deg) + " is no position");
      }
      fixes.push_back(
          {StampGpsSow(fix.header.stamp, options),
           Geodetic{DegToRad(fix.latitude_deg), DegToRad(fix.longitude_deg), fix.altitude_m}});
    } else {
      ++imu_index;
      RosImu imu;
      try {
        imu = DecodeImu(message.bytes, bag.wire());
      } catch (const RosDecodeError& e) {
        fail_imu("message " + std::to_string(imu_index) + " does not decode: " + e.what());
      }
      if (imu.orientation_covariance[0] == -1.0) {
        fail_imu("message " + std::to_string(imu_index) +
                 " has no orientation (orientation_covariance[0] = -1)");
      }
      if (!UnitQuaternion(imu.orientation)) {
        fail_imu("message " + std::to_string(imu_index) +
                 ": the orientation is not a unit quaternion");
      }
      attitudes.push_back({StampGpsSow(imu.header.stamp, options), imu.orientation.normalized()});
    }
  }
  if (fixes.empty()) {
    fail_fix(no_fix > 0 ? std::to_string(no_fix) + " messages, none with a fix (status < 0)"
                        : std::string("no fixes"));
  }
  if (attitudes.empty()) fail_imu("no orientations");
  SortUnique<Fix>(&fixes, [](const Fix& f) { return f.time; });
  SortUnique<Attitude>(&attitudes, [](const Attitude& a) { return a.time; });
  std::vector<double> times;
  for (const Fix& f : fixes) times.push_back(f.time);
  CheckGaps(times, options.max_gap_s, "fixes", fail_fix);
  times.clear();
  for (const Attitude& a : attitudes) times.push_back(a.time);
  CheckGaps(times, options.max_gap_s, "orientations", fail_imu);

  const LocalTangentFrame& frame = *options.frame;
  std::vector<Eigen::Vector3d> local;
  for (const Fix& f : fixes) local.push_back(frame.LocalFromGeodetic(f.position));
  std::vector<StampedPose> poses;
  std::size_t k = 0;
  for (const Attitude& a : attitudes) {
    if (a.time < fixes.front().time || a.time > fixes.back().time) continue;
    while (k + 2 < fixes.size() && fixes[k + 1].time < a.time) ++k;
    const double span = fixes[k + 1].time - fixes[k].time;
    const double w = std::clamp((a.time - fixes[k].time) / span, 0.0, 1.0);
    StampedPose pose;
    pose.time_gps_sow = a.time;
    pose.local_from_body.translation = (1.0 - w) * local[k] + w * local[k + 1];
    // The Imu's ENU is the tangent frame at the body's position, turned into the local frame.
    const Geodetic here = frame.GeodeticFromLocal(pose.local_from_body.translation);
    const Eigen::Matrix3d local_from_enu_here =
        frame.LocalFromNavRotation(here.latitude_rad, here.longitude_rad) *
        EnuFromNedRotation().transpose();
    pose.local_from_body.rotation = local_from_enu_here * a.enu_from_body.toRotationMatrix();
    poses.push_back(pose);
  }
  if (poses.size() < 2) {
    fail_imu("fewer than two orientations within the fixes' time span");
  }
  return poses;
}

}  // namespace

std::vector<StampedPose> ReadRosBagPoses(const std::string& path, const RosPoseOptions& options,
                                         std::string* topic_used) {
  std::unique_ptr<RosBagSource> bag = OpenRosBag(path, options.format);
  std::string wanted = options.topic;
  const bool tf_frames = !options.parent_frame.empty() || !options.child_frame.empty();
  if (wanted.empty() && tf_frames) wanted = "/tf";
  // Without a topic or frames: the only Odometry / PoseStamped / NavSatFix topic (TF needs the
  // frames).
  const RosBagTopic& topic =
      wanted.empty()
          ? ChooseRosTopic(*bag, wanted, {kOdometry, kPoseStamped, kNavSatFix}, "trajectory",
                           "trajectory.topic")
          : ChooseRosTopic(*bag, wanted,
                           {kOdometry, kPoseStamped, kTransformStamped, kTfMessage, kNavSatFix},
                           "trajectory", "trajectory.topic");
  const std::string type = RosTypeWithoutMsg(topic.type);
  if (type == kNavSatFix) return ReadNavSatFixPoses(*bag, topic, options, topic_used);
  if (topic_used != nullptr) *topic_used = topic.topic;
  const bool is_tf = type == kTfMessage || type == kTransformStamped;
  auto fail = [&](const std::string& problem) {
    throw Error(
        FileErrorMessage(path, "topic " + topic.topic + " (" + topic.type + "): " + problem));
  };
  if (is_tf && (options.parent_frame.empty() || options.child_frame.empty())) {
    fail(
        "a TF topic needs the transform's frames: trajectory.parent_frame and "
        "trajectory.child_frame");
  }
  bag->Select({topic.topic});
  const RosWire wire = bag->wire();
  std::vector<StampedPose> poses;
  RosBagMessage message;
  std::uint64_t index = 0;
  std::vector<std::string> seen_pairs;
  auto add = [&](const RosStampedPose& p) {
    if (!p.position.allFinite() || !UnitQuaternion(p.orientation)) {
      fail("message " + std::to_string(index) +
           ": the pose is not finite or its quaternion is not of unit length");
    }
    StampedPose s;
    s.time_gps_sow = StampGpsSow(p.header.stamp, options);
    s.local_from_body.rotation = p.orientation.normalized().toRotationMatrix();
    s.local_from_body.translation = p.position;
    poses.push_back(s);
  };
  auto strip = [](const std::string& f) { return !f.empty() && f[0] == '/' ? f.substr(1) : f; };
  while (bag->Next(&message)) {
    ++index;
    try {
      if (type == kOdometry) {
        add(DecodeOdometry(message.bytes, wire));
      } else if (type == kPoseStamped) {
        add(DecodePoseStamped(message.bytes, wire));
      } else {
        const std::vector<RosStampedPose> transforms =
            type == kTfMessage
                ? DecodeTfMessage(message.bytes, wire)
                : std::vector<RosStampedPose>{DecodeTransformStamped(message.bytes, wire)};
        for (const RosStampedPose& t : transforms) {
          const std::string pair = strip(t.header.frame_id) + " -> " + strip(t.child_frame_id);
          if (strip(t.header.frame_id) == strip(options.parent_frame) &&
              strip(t.child_frame_id) == strip(options.child_frame)) {
            add(t);
          } else if (seen_pairs.size() < 20 &&
                     std::find(seen_pairs.begin(), seen_pairs.end(), pair) == seen_pairs.end()) {
            seen_pairs.push_back(pair);
          }
        }
      }
    } catch (const RosDecodeError& e) {
      fail("message " + std::to_string(index) + " does not decode: " + e.what());
    }
  }
  if (poses.empty()) {
    std::string pairs;
    for (const std::string& p : seen_pairs) pairs += (pairs.empty() ? "" : ", ") + p;
    fail(is_tf ? "no transform " + options.parent_frame + " -> " + options.child_frame +
                     " (the topic has: " + (pairs.empty() ? "none" : pairs) + ")"
               : std::string("no poses"));
  }
  SortUnique<StampedPose>(&poses, [](const StampedPose& p) { return p.time_gps_sow; });
  std::vector<double> times;
  for (const StampedPose& p : poses) times.push_back(p.time_gps_sow);
  CheckGaps(times, options.max_gap_s, "poses", fail);
  return poses;
}

}  // namespace boresight

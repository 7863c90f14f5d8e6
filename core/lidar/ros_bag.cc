#include "core/lidar/ros_bag.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/util/error.h"

#ifdef BORESIGHT_HAVE_ROSBAG
#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

namespace boresight {
// A message given as its serialised bytes with its type, MD5 and definition: what the writer
// hands to librosbag (its traits are per instance, like topic_tools::ShapeShifter's).
struct RawRosMessage {
  const std::string* type;
  const std::string* md5;
  const std::string* definition;
  const std::vector<std::uint8_t>* bytes;
};
}  // namespace boresight

namespace ros {
namespace message_traits {
template <>
struct IsMessage<boresight::RawRosMessage> : TrueType {};
template <>
struct MD5Sum<boresight::RawRosMessage> {
  static const char* value(const boresight::RawRosMessage& m) { return m.md5->c_str(); }
  static const char* value() { return "*"; }
};
template <>
struct DataType<boresight::RawRosMessage> {
  static const char* value(const boresight::RawRosMessage& m) { return m.type->c_str(); }
  static const char* value() { return "*"; }
};
template <>
struct Definition<boresight::RawRosMessage> {
  static const char* value(const boresight::RawRosMessage& m) { return m.definition->c_str(); }
  static const char* value() { return ""; }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<boresight::RawRosMessage> {
  template <typename Stream>
  static void write(Stream& stream, const boresight::RawRosMessage& m) {
    if (!m.bytes->empty()) {
      std::memcpy(stream.advance(static_cast<std::uint32_t>(m.bytes->size())), m.bytes->data(),
                  m.bytes->size());
    }
  }
  template <typename Stream>
  static void read(Stream&, boresight::RawRosMessage&) {}
  static std::uint32_t serializedLength(const boresight::RawRosMessage& m) {
    return static_cast<std::uint32_t>(m.bytes->size());
  }
};
}  // namespace serialization
}  // namespace ros
#endif

namespace boresight {
namespace {

[[maybe_unused]] std::string Unsupported() {
  return "this build of boresight has no ROS 1 bag support (it was built without Debian's "
         "librosbag-dev)";
}

[[maybe_unused]] double Seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

#ifdef BORESIGHT_HAVE_ROSBAG

bool RosBagSupported() { return true; }

struct RosBagReader::Impl {
  rosbag::Bag bag;
  std::unique_ptr<rosbag::View> view;
  rosbag::View::iterator it;
  bool started = false;
  std::uint64_t total = 0;
  std::uint64_t read = 0;
};

RosBagReader::RosBagReader(const std::string& path) : path_(path), impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(FileErrorMessage(path, "no such ROS bag file"));
  }
  file_bytes_ = std::filesystem::file_size(path, ec);
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
    rosbag::View all(impl_->bag);
    std::map<std::string, RosBagTopic> by_topic;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      RosBagTopic& t = by_topic[c->topic];
      t.topic = c->topic;
      if (t.type.empty()) {
        t.type = c->datatype;
        t.md5 = c->md5sum;
      }
    }
    for (auto& [name, t] : by_topic) {
      rosbag::View one(impl_->bag, rosbag::TopicQuery(name));
      t.messages = one.size();
      if (t.messages > 0) {
        t.first_time_unix_s = one.getBeginTime().toSec();
        t.last_time_unix_s = one.getEndTime().toSec();
      }
      topics_.push_back(t);
    }
  } catch (const std::exception& e) {
    throw Error(FileErrorMessage(path, std::string("not a readable ROS 1 bag: ") + e.what()));
  }
}

RosBagReader::~RosBagReader() = default;

void RosBagReader::Select(const std::vector<std::string>& topics) {
  for (const std::string& topic : topics) {
    bool found = false;
    for (const RosBagTopic& t : topics_) found = found || t.topic == topic;
    if (!found) {
      std::string list;
      for (const RosBagTopic& t : topics_) list += (list.empty() ? "" : ", ") + t.topic + " (" + t.type + ")";
      throw Error(FileErrorMessage(path_, "topic '" + topic + "' is not in the bag (it has: " +
                                              (list.empty() ? "no topics" : list) + ")"));
    }
  }
  try {
    impl_->view = std::make_unique<rosbag::View>(impl_->bag, rosbag::TopicQuery(topics));
    impl_->total = impl_->view->size();
  } catch (const std::exception& e) {
    throw Error(FileErrorMessage(path_, std::string("cannot read the bag's index: ") + e.what()));
  }
}

bool RosBagReader::Next(RosBagMessage* message) {
  if (!impl_->view) throw Error(FileErrorMessage(path_, "RosBagReader: Select() first"));
  try {
    if (!impl_->started) {
      impl_->it = impl_->view->begin();
      impl_->started = true;
    } else {
      ++impl_->it;
    }
    if (impl_->it == impl_->view->end()) return false;
    const rosbag::MessageInstance& m = *impl_->it;
    message->topic = m.getTopic();
    message->type = m.getDataType();
    message->record_time_ns = static_cast<std::int64_t>(m.getTime().toNSec());
    message->bytes.resize(m.size());
    ros::serialization::OStream stream(message->bytes.data(),
                                       static_cast<std::uint32_t>(message->bytes.size()));
    m.write(stream);
    ++impl_->read;
    return true;
  } catch (const std::exception& e) {
    throw Error(FileErrorMessage(path_, "message " + std::to_string(impl_->read + 1) +
                                            " of the selected topics: corrupt or truncated "
                                            "bag: " +
                                            e.what()));
  }
}

double RosBagReader::FractionRead() const {
  return impl_->total == 0 ? 1.0
                           : static_cast<double>(impl_->read) / static_cast<double>(impl_->total);
}

struct RosBagWriter::Impl {
  rosbag::Bag bag;
  bool open = false;
};

RosBagWriter::RosBagWriter(const std::string& path) : path_(path), impl_(std::make_unique<Impl>()) {
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
    impl_->open = true;
  } catch (const std::exception& e) {
    throw Error(FileErrorMessage(path, std::string("cannot write a ROS bag: ") + e.what()));
  }
}

RosBagWriter::~RosBagWriter() {
  try {
    Close();
  } catch (...) {
  }
}

void RosBagWriter::Write(const std::string& topic, std::int64_t record_time_ns,
                         const std::string& type, const std::string& md5,
                         const std::string& definition, const std::vector<std::uint8_t>& bytes) {
  try {
    ros::Time time;
    time.fromNSec(static_cast<std::uint64_t>(record_time_ns));
    impl_->bag.write(topic, time, RawRosMessage{&type, &md5, &definition, &bytes});
  } catch (const std::exception& e) {
    throw Error(FileErrorMessage(path_, "cannot write topic " + topic + ": " + e.what()));
  }
}

void RosBagWriter::Close() {
  if (!impl_->open) return;
  impl_->open = false;
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    throw Error(FileErrorMessage(path_, std::string("cannot finish the ROS bag: ") + e.what()));
  }
}

#else  // no librosbag

bool RosBagSupported() { return false; }
struct RosBagReader::Impl {};
RosBagReader::RosBagReader(const std::string& path) : path_(path) {
  throw Error(FileErrorMessage(path, Unsupported()));
}
RosBagReader::~RosBagReader() = default;
void RosBagReader::Select(const std::vector<std::string>&) {}
bool RosBagReader::Next(RosBagMessage*) { return false; }
double RosBagReader::FractionRead() const { return 1.0; }
struct RosBagWriter::Impl {};
RosBagWriter::RosBagWriter(const std::string& path) : path_(path) {
  throw Error(FileErrorMessage(path, Unsupported()));
}
RosBagWriter::~RosBagWriter() = default;
void RosBagWriter::Write(const std::string&, std::int64_t, const std::string&, const std::string&,
                         const std::string&, const std::vector<std::uint8_t>&) {}
void RosBagWriter::Close() {}

#endif

std::string DescribeRosBag(const RosBagReader& bag) {
  std::ostringstream out;
  std::uint64_t messages = 0;
  for (const RosBagTopic& t : bag.topics()) messages += t.messages;
  out << bag.path() << ": ROS 1 bag, " << bag.file_bytes() << " bytes, " << bag.topics().size()
      << " topics, " << messages << " messages\n";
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

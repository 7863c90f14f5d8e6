#include "core/lidar/ros_bag.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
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

// The structure of a bag (format 2.0) checked before librosbag sees it: librosbag trusts the
// lengths it reads (a corrupt header length made it allocate gigabytes; record lengths inside a
// chunk and index offsets are not checked against the chunk). Every top-level record must fit
// in the file, uncompressed chunks' records in their chunk, index entries must point at message
// records of the chunk they follow, chunk infos at chunks, the bag header's index_pos at a
// record. Compressed chunks (bz2, lz4) are checked by their declared size only: their
// decompressed contents are left to librosbag. Throws Error with the byte offset.
class BagStructureCheck {
 public:
  BagStructureCheck(const std::string& path) : path_(path) {
    file_ = std::fopen(path.c_str(), "rb");
    if (file_ == nullptr) throw Error(FileErrorMessage(path, "cannot open"));
    std::fseek(file_, 0, SEEK_END);
    size_ = static_cast<std::uint64_t>(std::ftell(file_));
  }
  ~BagStructureCheck() { std::fclose(file_); }

  void Run() {
    std::string magic = Read(0, 13, "the bag's version line");
    if (magic != "#ROSBAG V2.0\n") {
      Fail(0, magic.rfind("#ROSBAG V", 0) == 0
                  ? "ROS bag version " + magic.substr(9, 3) + " (only 2.0, ROS 1's, is read)"
                  : "not a ROS 1 bag (no '#ROSBAG V2.0' line)");
    }
    std::uint64_t pos = 13;
    std::uint64_t index_pos = 0;
    bool have_bag_header = false;
    std::uint64_t last_chunk_size = 0;
    std::vector<std::uint32_t> last_chunk_messages;  // offsets; empty for compressed chunks
    bool last_chunk_compressed = false;
    while (pos < size_) {
      const Record r = ReadRecord(pos, size_, "record");
      if (r.op == 0x03) {
        have_bag_header = true;
        index_pos = r.U64("index_pos");
      } else if (r.op == 0x05) {
        chunks_.insert(pos);
        const std::string compression = r.Text("compression");
        const std::uint64_t size = r.U32("size");
        last_chunk_size = size;
        last_chunk_messages.clear();
        last_chunk_compressed = compression != "none";
        if (compression == "none") {
          if (size != r.data_len) Fail(pos, "uncompressed chunk's size differs from its data");
          std::uint64_t inner = r.data_pos;
          while (inner < r.data_pos + r.data_len) {
            const Record m = ReadRecord(inner, r.data_pos + r.data_len, "chunk record");
            if (m.op == 0x02)
              last_chunk_messages.push_back(static_cast<std::uint32_t>(inner - r.data_pos));
            else if (m.op != 0x07)
              Fail(inner, "unexpected record op " + std::to_string(m.op) + " inside a chunk");
            inner = m.data_pos + m.data_len;
          }
        } else if (compression == "bz2" || compression == "lz4") {
          if (size > (1ull << 30))
            Fail(pos, "chunk of " + std::to_string(size) + " bytes announced");
        } else {
          Fail(pos, "unknown chunk compression '" + compression + "'");
        }
      } else if (r.op == 0x04) {
        const std::uint64_t count = r.U32("count");
        if (r.data_len != count * 12) Fail(pos, "index data length differs from its count");
        const std::string entries = Read(r.data_pos, r.data_len, "index entries");
        for (std::uint64_t k = 0; k < count; ++k) {
          std::uint32_t offset = 0;
          std::memcpy(&offset, entries.data() + k * 12 + 8, 4);
          const bool ok = last_chunk_compressed
                              ? offset < last_chunk_size
                              : std::binary_search(last_chunk_messages.begin(),
                                                   last_chunk_messages.end(), offset);
          if (!ok) Fail(r.data_pos + k * 12, "index entry points at no message of its chunk");
        }
      } else if (r.op == 0x06) {
        chunk_infos_.push_back({pos, r.U64("chunk_pos")});
      } else if (r.op != 0x07) {
        Fail(pos, "unknown record op " + std::to_string(r.op));
      }
      records_.insert(pos);
      pos = r.data_pos + r.data_len;
    }
    if (!have_bag_header) Fail(13, "no bag header record");
    if (index_pos != 0 && records_.count(index_pos) == 0) {
      Fail(13, "the bag header's index_pos " + std::to_string(index_pos) + " is not a record");
    }
    for (const auto& [at, chunk_pos] : chunk_infos_) {
      if (chunks_.count(chunk_pos) == 0) Fail(at, "chunk info points at no chunk");
    }
  }

 private:
  struct Record {
    const BagStructureCheck* check;
    std::uint64_t pos = 0;
    std::map<std::string, std::string> fields;
    int op = -1;
    std::uint64_t data_pos = 0, data_len = 0;
    const std::string& Field(const std::string& name, std::size_t size) const {
      auto it = fields.find(name);
      if (it == fields.end() || (size > 0 && it->second.size() != size)) {
        check->Fail(pos, "record op " + std::to_string(op) + " lacks its field '" + name + "'");
      }
      return it->second;
    }
    std::uint64_t U64(const std::string& name) const {
      std::uint64_t v = 0;
      std::memcpy(&v, Field(name, 8).data(), 8);
      return v;
    }
    std::uint32_t U32(const std::string& name) const {
      std::uint32_t v = 0;
      std::memcpy(&v, Field(name, 4).data(), 4);
      return v;
    }
    std::string Text(const std::string& name) const { return Field(name, 0); }
  };

  [[noreturn]] void Fail(std::uint64_t at, const std::string& problem) const {
    throw Error(FileErrorMessage(path_, at, "corrupt or truncated ROS bag: " + problem));
  }

  std::string Read(std::uint64_t at, std::uint64_t n, const char* what) const {
    if (at > size_ || n > size_ - at)
      Fail(at, std::string(what) + " runs past the end of the file");
    std::string bytes(n, '\0');
    if (std::fseek(file_, static_cast<long>(at), SEEK_SET) != 0 ||
        (n > 0 && std::fread(bytes.data(), 1, n, file_) != n)) {
      Fail(at, std::string("cannot read ") + what);
    }
    return bytes;
  }

  std::uint32_t U32At(std::uint64_t at, std::uint64_t end, const char* what) const {
    if (at + 4 > end) Fail(at, std::string(what) + " cut off");
    std::uint32_t v = 0;
    std::memcpy(&v, Read(at, 4, what).data(), 4);
    return v;
  }

  // A record's header (fields) and where its data is; the whole record must end by `end`.
  Record ReadRecord(std::uint64_t pos, std::uint64_t end, const char* what) const {
    Record r;
    r.check = this;
    r.pos = pos;
    const std::uint32_t header_len = U32At(pos, end, what);
    if (header_len > (1u << 20) || pos + 4 + header_len + 4 > end) {
      Fail(pos,
           std::string(what) + " header of " + std::to_string(header_len) + " bytes does not fit");
    }
    r.fields = ParseFields(Read(pos + 4, header_len, what), pos, "header");
    auto op = r.fields.find("op");
    if (op == r.fields.end() || op->second.size() != 1) Fail(pos, std::string(what) + " has no op");
    r.op = static_cast<std::uint8_t>(op->second[0]);
    const std::uint64_t data_len_pos = pos + 4 + header_len;
    r.data_len = U32At(data_len_pos, end, what);
    r.data_pos = data_len_pos + 4;
    if (r.data_len > end - r.data_pos) {
      Fail(pos, std::string(what) + " data of " + std::to_string(r.data_len) + " bytes runs past " +
                    (end == size_ ? "the end of the file" : "its chunk"));
    }
    // A connection record's data is a second header (topic, type, md5sum, definition), which
    // librosbag parses without checking its field lengths.
    if (r.op == 0x07) (void)ParseFields(Read(r.data_pos, r.data_len, what), pos, "connection data");
    return r;
  }

  // The name=value fields of a record header (each a 4-byte length, then the bytes).
  std::map<std::string, std::string> ParseFields(const std::string& bytes, std::uint64_t pos,
                                                 const std::string& what) const {
    std::map<std::string, std::string> fields;
    std::size_t at = 0;
    while (at < bytes.size()) {
      if (at + 4 > bytes.size()) Fail(pos, what + " field length cut off");
      std::uint32_t field_len = 0;
      std::memcpy(&field_len, bytes.data() + at, 4);
      at += 4;
      if (field_len > bytes.size() - at) Fail(pos, what + " field runs past its end");
      const std::string field = bytes.substr(at, field_len);
      at += field_len;
      const std::size_t eq = field.find('=');
      if (eq == std::string::npos) Fail(pos, what + " field without '='");
      fields[field.substr(0, eq)] = field.substr(eq + 1);
    }
    return fields;
  }

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t size_ = 0;
  std::set<std::uint64_t> records_, chunks_;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> chunk_infos_;
};

}  // namespace

#ifdef BORESIGHT_HAVE_ROSBAG

bool RosBagSupported() { return true; }

// librosbag's Bag loads its encryption plugin (dlopen) when constructed and unloads it
// (dlclose) when destroyed, unless another Bag still holds it: one Bag kept for the process's
// life keeps the plugin loaded, so that opening a bag costs a file open rather than a library
// load (the fuzz target, which opens each input five times: 24 -> 172 inputs/s).
static const rosbag::Bag& KeepEncryptionPluginLoaded() {
  static const rosbag::Bag* const bag = new rosbag::Bag;  // never destroyed, on purpose
  return *bag;
}

struct RosBagReader::Impl {
  const rosbag::Bag& plugin_holder = KeepEncryptionPluginLoaded();  // before `bag`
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
  BagStructureCheck(path).Run();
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
      for (const RosBagTopic& t : topics_)
        list += (list.empty() ? "" : ", ") + t.topic + " (" + t.type + ")";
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
  const rosbag::Bag& plugin_holder = KeepEncryptionPluginLoaded();  // before `bag`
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

}  // namespace boresight

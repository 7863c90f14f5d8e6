#include "core/lidar/ros2_bag.h"

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace fs = std::filesystem;
namespace {

constexpr char kSqliteMagic[] = "SQLite format 3";  // + NUL: the first 16 bytes

[[noreturn]] void Fail(const std::string& file, const std::string& problem) {
  throw Error(FileErrorMessage(file, problem));
}

std::string UriPath(const std::string& path) {
  std::string uri = "file:";
  for (const char c : fs::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#') {
      char hex[4];
      std::snprintf(hex, sizeof(hex), "%%%02X", static_cast<unsigned char>(c));
      uri += hex;
    } else {
      uri += c;
    }
  }
  return uri + "?immutable=1";
}

// The SQLite header says how many pages the file holds: a shorter file was cut off.
void CheckSqliteHeader(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) Fail(path, "cannot open");
  unsigned char header[100];
  const std::size_t n = std::fread(header, 1, sizeof(header), file);
  std::fseek(file, 0, SEEK_END);
  const long size = std::ftell(file);
  std::fclose(file);
  if (n < 16 || std::memcmp(header, kSqliteMagic, 16) != 0) {
    Fail(path, "not a ROS 2 bag (.db3): no SQLite header");
  }
  if (n < sizeof(header)) Fail(path, "truncated ROS 2 bag: " + std::to_string(n) + " bytes");
  auto be32 = [&](int at) {
    return (std::uint32_t{header[at]} << 24) | (std::uint32_t{header[at + 1]} << 16) |
           (std::uint32_t{header[at + 2]} << 8) | header[at + 3];
  };
  const std::uint32_t page = (std::uint32_t{header[16]} << 8) | header[17];
  const std::uint64_t page_size = page == 1 ? 65536 : page;
  const std::uint64_t pages = be32(28);
  // The page count is valid when its "version-valid-for" equals the change counter.
  if (be32(92) == be32(24) && pages > 0 && static_cast<std::uint64_t>(size) < pages * page_size) {
    Fail(path, "truncated ROS 2 bag: its SQLite header counts " + std::to_string(pages) +
                   " pages of " + std::to_string(page_size) + " bytes, the file has " +
                   std::to_string(size) + " bytes");
  }
}

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& file) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      const std::string problem = sqlite3_errmsg(db);
      sqlite3_finalize(stmt_);
      Fail(file, "not a readable ROS 2 bag: " + problem);
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* get() const { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

struct Db3Topic {
  std::int64_t id = 0;
  std::string name, type, serialization_format;
};

std::vector<std::string> Db3FilesOf(const std::string& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return {path};
  if (!fs::is_directory(path, ec)) Fail(path, "no such ROS 2 bag (folder or .db3 file)");
  const fs::path metadata = fs::path(path) / "metadata.yaml";
  std::vector<std::string> files;
  if (fs::is_regular_file(metadata, ec)) {
    try {
      const YAML::Node info = YAML::LoadFile(metadata.string())["rosbag2_bagfile_information"];
      if (!info.IsMap()) Fail(metadata.string(), "no rosbag2_bagfile_information map");
      const std::string storage =
          info["storage_identifier"] ? info["storage_identifier"].as<std::string>() : "sqlite3";
      if (storage != "sqlite3") {
        Fail(metadata.string(), "storage '" + storage + "' (only sqlite3 .db3 bags are read)");
      }
      if (info["compression_format"] && !info["compression_format"].as<std::string>().empty()) {
        Fail(metadata.string(), "compressed bag (" + info["compression_format"].as<std::string>() +
                                    "): decompress it first (ros2 bag convert)");
      }
      for (const YAML::Node& f : info["relative_file_paths"]) {
        fs::path file = fs::path(path) / f.as<std::string>();
        // Early rosbag2 versions listed the files with the bag folder's name in front.
        if (!fs::exists(file, ec) && fs::exists(fs::path(path).parent_path() / f.as<std::string>()))
          file = fs::path(path).parent_path() / f.as<std::string>();
        if (!fs::is_regular_file(file, ec)) {
          Fail(metadata.string(), "lists " + f.as<std::string>() + ", which is not in the bag");
        }
        files.push_back(file.string());
      }
    } catch (const YAML::Exception& e) {
      Fail(metadata.string(), std::string("not a rosbag2 metadata file: ") + e.what());
    }
    if (files.empty()) Fail(metadata.string(), "lists no .db3 files (relative_file_paths)");
    return files;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(path, ec)) {
    if (e.path().extension() == ".db3") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) Fail(path, "not a ROS 2 bag: neither metadata.yaml nor .db3 files");
  return files;
}

}  // namespace

// One open .db3 file.
struct Ros2BagReader::Db3 {
  std::string path;
  sqlite3* db = nullptr;
  std::vector<Db3Topic> topics;
  std::map<std::int64_t, std::size_t> topic_index;  // topic id -> index in topics_ (selected)
  sqlite3_stmt* stream = nullptr;
  bool by_rowid = false;
  std::vector<std::int64_t> rowids;
  std::size_t next_rowid = 0;

  explicit Db3(const std::string& file) : path(file) {
    CheckSqliteHeader(file);
    if (sqlite3_open_v2(UriPath(file).c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI,
                        nullptr) != SQLITE_OK) {
      const std::string problem = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
      sqlite3_close_v2(db);
      db = nullptr;
      Fail(file, "cannot open as a ROS 2 bag: " + problem);
    }
    try {
      sqlite3_db_config(db, SQLITE_DBCONFIG_DEFENSIVE, 1, nullptr);
      sqlite3_exec(db, "PRAGMA cell_size_check = ON", nullptr, nullptr, nullptr);
      Statement s(db, "SELECT id, name, type, serialization_format FROM topics ORDER BY id", file);
      int rc;
      while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
        Db3Topic t;
        t.id = sqlite3_column_int64(s.get(), 0);
        t.name = Text(s.get(), 1);
        t.type = Text(s.get(), 2);
        t.serialization_format = Text(s.get(), 3);
        topics.push_back(t);
      }
      Check(rc, "its topics table");
    } catch (...) {
      sqlite3_close_v2(db);  // the destructor does not run for a throwing constructor
      throw;
    }
  }
  ~Db3() {
    sqlite3_finalize(stream);
    sqlite3_close_v2(db);
  }

  static std::string Text(sqlite3_stmt* s, int column) {
    const unsigned char* text = sqlite3_column_text(s, column);
    return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text));
  }
  void Check(int rc, const std::string& what) const {
    if (rc != SQLITE_DONE && rc != SQLITE_ROW) {
      Fail(path, "corrupt or truncated ROS 2 bag, reading " + what + ": " + sqlite3_errmsg(db));
    }
  }
};

Ros2BagReader::Ros2BagReader(const std::string& path) : path_(path) {
  files_ = Db3FilesOf(path);
  std::map<std::string, std::size_t> by_name;
  std::map<std::string, RosBagTopic> topics;
  std::map<std::string, std::string> formats;
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> spans;
  for (const std::string& file : files_) {
    std::error_code ec;
    file_bytes_ += fs::file_size(file, ec);
    Db3 db3(file);
    std::map<std::int64_t, std::string> names;
    for (const Db3Topic& t : db3.topics) {
      names[t.id] = t.name;
      RosBagTopic& topic = topics[t.name];
      if (topic.topic.empty()) {
        topic.topic = t.name;
        topic.type = t.type;
        formats[t.name] = t.serialization_format;
        spans[t.name] = {std::numeric_limits<std::int64_t>::max(),
                         std::numeric_limits<std::int64_t>::min()};
      }
    }
    Statement s(db3.db,
                "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages "
                "GROUP BY topic_id",
                file);
    int rc;
    while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
      auto name = names.find(sqlite3_column_int64(s.get(), 0));
      if (name == names.end()) {
        Fail(file, "corrupt ROS 2 bag: messages of topic id " +
                       std::to_string(sqlite3_column_int64(s.get(), 0)) +
                       ", which its topics table does not have");
      }
      topics[name->second].messages += static_cast<std::uint64_t>(sqlite3_column_int64(s.get(), 1));
      auto& span = spans[name->second];
      span.first = std::min<std::int64_t>(span.first, sqlite3_column_int64(s.get(), 2));
      span.second = std::max<std::int64_t>(span.second, sqlite3_column_int64(s.get(), 3));
    }
    db3.Check(rc, "its messages table");
  }
  for (auto& [name, t] : topics) {
    if (t.messages > 0) {
      t.first_time_unix_s = static_cast<double>(spans[name].first) * 1e-9;
      t.last_time_unix_s = static_cast<double>(spans[name].second) * 1e-9;
    }
    topics_.push_back(t);
    serialization_formats_.push_back(formats[name]);
  }
}

Ros2BagReader::~Ros2BagReader() = default;

void Ros2BagReader::Select(const std::vector<std::string>& topics) {
  total_ = 0;
  for (const std::string& topic : topics) {
    std::size_t found = topics_.size();
    for (std::size_t i = 0; i < topics_.size(); ++i) {
      if (topics_[i].topic == topic) found = i;
    }
    if (found == topics_.size()) {
      Fail(path_, "topic '" + topic + "' is not in the bag (it has: " + RosTopicList(*this) + ")");
    }
    if (serialization_formats_[found] != "cdr") {
      Fail(path_, "topic " + topic + " is serialised as '" + serialization_formats_[found] +
                      "' (only cdr is read)");
    }
    total_ += topics_[found].messages;
  }
  selected_ = topics;
  db3_.reset();
  next_file_ = 0;
  read_ = 0;
}

bool Ros2BagReader::OpenNextFile() {
  while (next_file_ < files_.size()) {
    auto db3 = std::make_unique<Db3>(files_[next_file_++]);
    std::string ids;
    for (const Db3Topic& t : db3->topics) {
      for (std::size_t i = 0; i < topics_.size(); ++i) {
        if (topics_[i].topic != t.name ||
            std::find(selected_.begin(), selected_.end(), t.name) == selected_.end()) {
          continue;
        }
        db3->topic_index[t.id] = i;
        ids += (ids.empty() ? "" : ",") + std::to_string(t.id);
      }
    }
    if (ids.empty()) continue;
    const std::string where = " FROM messages WHERE topic_id IN (" + ids + ")";
    const std::string order = " ORDER BY timestamp, id";
    // Without an index on timestamp SQLite would sort the messages' data in a temporary
    // B-tree: sort their row ids instead and fetch the messages one by one.
    {
      Statement plan(db3->db, "EXPLAIN QUERY PLAN SELECT topic_id, timestamp, data" + where + order,
                     db3->path);
      int rc;
      while ((rc = sqlite3_step(plan.get())) == SQLITE_ROW) {
        if (Db3::Text(plan.get(), 3).find("TEMP B-TREE") != std::string::npos) db3->by_rowid = true;
      }
      db3->Check(rc, "its query plan");
    }
    std::string sql = "SELECT topic_id, timestamp, data" + where + order;
    if (db3->by_rowid) {
      Statement rows(db3->db, "SELECT rowid" + where + order, db3->path);
      int rc;
      while ((rc = sqlite3_step(rows.get())) == SQLITE_ROW) {
        db3->rowids.push_back(sqlite3_column_int64(rows.get(), 0));
      }
      db3->Check(rc, "its messages' order");
      sql = "SELECT topic_id, timestamp, data FROM messages WHERE rowid = ?";
    }
    if (sqlite3_prepare_v2(db3->db, sql.c_str(), -1, &db3->stream, nullptr) != SQLITE_OK) {
      Fail(db3->path, std::string("not a readable ROS 2 bag: ") + sqlite3_errmsg(db3->db));
    }
    db3_ = std::move(db3);
    return true;
  }
  return false;
}

bool Ros2BagReader::Next(RosBagMessage* message) {
  if (selected_.empty()) Fail(path_, "Ros2BagReader: Select() first");
  while (true) {
    if (!db3_ && !OpenNextFile()) return false;
    Db3& f = *db3_;
    if (f.by_rowid) {
      if (f.next_rowid == f.rowids.size()) {
        db3_.reset();
        continue;
      }
      sqlite3_reset(f.stream);
      sqlite3_bind_int64(f.stream, 1, f.rowids[f.next_rowid++]);
    }
    const int rc = sqlite3_step(f.stream);
    if (rc == SQLITE_DONE && !f.by_rowid) {
      db3_.reset();
      continue;
    }
    if (rc != SQLITE_ROW) {
      std::string topics;
      for (const std::string& t : selected_) topics += (topics.empty() ? "" : ", ") + t;
      Fail(f.path, "topic " + topics + ", message " + std::to_string(read_ + 1) +
                       ": corrupt or truncated ROS 2 bag: " +
                       (rc == SQLITE_DONE ? std::string("the message vanished")
                                          : std::string(sqlite3_errmsg(f.db))));
    }
    auto topic = f.topic_index.find(sqlite3_column_int64(f.stream, 0));
    if (topic == f.topic_index.end()) Fail(f.path, "corrupt ROS 2 bag: a message of no topic");
    message->topic = topics_[topic->second].topic;
    message->type = topics_[topic->second].type;
    message->record_time_ns = sqlite3_column_int64(f.stream, 1);
    const void* data = sqlite3_column_blob(f.stream, 2);
    const int size = sqlite3_column_bytes(f.stream, 2);
    message->bytes.resize(static_cast<std::size_t>(size));
    if (size > 0) std::memcpy(message->bytes.data(), data, static_cast<std::size_t>(size));
    ++read_;
    return true;
  }
}

double Ros2BagReader::FractionRead() const {
  return total_ == 0 ? 1.0
                     : std::min(1.0, static_cast<double>(read_) / static_cast<double>(total_));
}

struct Ros2BagWriter::Impl {
  sqlite3* db = nullptr;
  sqlite3_stmt* insert = nullptr;
  sqlite3_stmt* insert_topic = nullptr;
  struct Topic {
    std::int64_t id = 0;
    std::string type;
    std::uint64_t messages = 0;
  };
  std::map<std::string, Topic> topics;
  std::vector<std::string> topic_order;
  std::int64_t first_ns = std::numeric_limits<std::int64_t>::max();
  std::int64_t last_ns = std::numeric_limits<std::int64_t>::min();
  std::uint64_t messages = 0;
  bool open = false;
  ~Impl() {
    sqlite3_finalize(insert);
    sqlite3_finalize(insert_topic);
    sqlite3_close_v2(db);
  }
};

Ros2BagWriter::Ros2BagWriter(const std::string& folder) : impl_(std::make_unique<Impl>()) {
  fs::path dir = fs::absolute(folder).lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();
  folder_ = dir.string();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) Fail(folder_, "cannot create the ROS 2 bag folder: " + ec.message());
  db3_path_ = (dir / (dir.filename().string() + "_0.db3")).string();
  fs::remove(db3_path_, ec);
  fs::remove(dir / "metadata.yaml", ec);
  if (sqlite3_open_v2(db3_path_.c_str(), &impl_->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                      nullptr) != SQLITE_OK) {
    const std::string problem = impl_->db != nullptr ? sqlite3_errmsg(impl_->db) : "out of memory";
    sqlite3_close_v2(impl_->db);
    impl_->db = nullptr;
    Fail(db3_path_, "cannot write a ROS 2 bag: " + problem);
  }
  // rosbag2's schema.
  const char* schema =
      "PRAGMA journal_mode = MEMORY; PRAGMA synchronous = OFF;"
      "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
      "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
      "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
      "BEGIN TRANSACTION;";
  char* message = nullptr;
  if (sqlite3_exec(impl_->db, schema, nullptr, nullptr, &message) != SQLITE_OK ||
      sqlite3_prepare_v2(impl_->db,
                         "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", -1,
                         &impl_->insert, nullptr) != SQLITE_OK ||
      sqlite3_prepare_v2(impl_->db,
                         "INSERT INTO topics (name, type, serialization_format, "
                         "offered_qos_profiles) VALUES (?, ?, 'cdr', '')",
                         -1, &impl_->insert_topic, nullptr) != SQLITE_OK) {
    const std::string problem = message != nullptr ? message : sqlite3_errmsg(impl_->db);
    sqlite3_free(message);
    Fail(db3_path_, "cannot write a ROS 2 bag: " + problem);
  }
  impl_->open = true;
}

Ros2BagWriter::~Ros2BagWriter() {
  try {
    Close();
  } catch (...) {
  }
}

void Ros2BagWriter::Write(const std::string& topic, std::int64_t record_time_ns,
                          const std::string& type, const std::vector<std::uint8_t>& cdr) {
  if (!impl_->open) Fail(db3_path_, "Ros2BagWriter: written after Close()");
  auto fail = [&] {
    Fail(db3_path_, "cannot write topic " + topic + ": " + sqlite3_errmsg(impl_->db));
  };
  auto it = impl_->topics.find(topic);
  if (it == impl_->topics.end()) {
    sqlite3_reset(impl_->insert_topic);
    sqlite3_bind_text(impl_->insert_topic, 1, topic.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(impl_->insert_topic, 2, type.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(impl_->insert_topic) != SQLITE_DONE) fail();
    it = impl_->topics.emplace(topic, Impl::Topic{sqlite3_last_insert_rowid(impl_->db), type, 0})
             .first;
    impl_->topic_order.push_back(topic);
  } else if (it->second.type != type) {
    Fail(db3_path_, "topic " + topic + " written as " + type + " and as " + it->second.type);
  }
  sqlite3_reset(impl_->insert);
  sqlite3_bind_int64(impl_->insert, 1, it->second.id);
  sqlite3_bind_int64(impl_->insert, 2, record_time_ns);
  sqlite3_bind_blob(impl_->insert, 3, cdr.empty() ? "" : static_cast<const void*>(cdr.data()),
                    static_cast<int>(cdr.size()), SQLITE_STATIC);
  if (sqlite3_step(impl_->insert) != SQLITE_DONE) fail();
  ++it->second.messages;
  ++impl_->messages;
  impl_->first_ns = std::min(impl_->first_ns, record_time_ns);
  impl_->last_ns = std::max(impl_->last_ns, record_time_ns);
}

void Ros2BagWriter::Close() {
  if (!impl_->open) return;
  impl_->open = false;
  char* message = nullptr;
  if (sqlite3_exec(impl_->db,
                   "CREATE INDEX timestamp_idx ON messages (timestamp ASC); COMMIT TRANSACTION;",
                   nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string problem = message != nullptr ? message : "";
    sqlite3_free(message);
    Fail(db3_path_, "cannot finish the ROS 2 bag: " + problem);
  }
  const std::int64_t start = impl_->messages > 0 ? impl_->first_ns : 0;
  const std::int64_t duration = impl_->messages > 0 ? impl_->last_ns - impl_->first_ns : 0;
  const std::string db3_name = fs::path(db3_path_).filename().string();
  std::ostringstream out;
  out << "rosbag2_bagfile_information:\n"
      << "  version: 5\n"
      << "  storage_identifier: sqlite3\n"
      << "  duration:\n    nanoseconds: " << duration << "\n"
      << "  starting_time:\n    nanoseconds_since_epoch: " << start << "\n"
      << "  message_count: " << impl_->messages << "\n"
      << "  topics_with_message_count:\n";
  for (const std::string& name : impl_->topic_order) {
    const Impl::Topic& t = impl_->topics[name];
    out << "    - topic_metadata:\n"
        << "        name: " << name << "\n"
        << "        type: " << t.type << "\n"
        << "        serialization_format: cdr\n"
        << "        offered_qos_profiles: \"\"\n"
        << "      message_count: " << t.messages << "\n";
  }
  out << "  compression_format: \"\"\n"
      << "  compression_mode: \"\"\n"
      << "  relative_file_paths:\n    - " << db3_name << "\n"
      << "  files:\n    - path: " << db3_name << "\n"
      << "      starting_time:\n        nanoseconds_since_epoch: " << start << "\n"
      << "      duration:\n        nanoseconds: " << duration << "\n"
      << "      message_count: " << impl_->messages << "\n";
  WriteFileAtomically((fs::path(folder_) / "metadata.yaml").string(), out.str());
}

}  // namespace boresight

#include "core/nav/sbet.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "core/geometry/pose.h"
#include "core/util/error.h"

namespace boresight {
namespace {

static_assert(sizeof(double) == 8, "SBET needs 64-bit doubles");
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "SBET I/O assumes a little-endian host"
#endif

constexpr std::size_t kBlockRecords = 8192;
constexpr double kSecondsPerGpsWeek = 604800.0;

const char* kFieldNames[kSbetFieldsPerRecord] = {
    "time",           "latitude",       "longitude",      "altitude",       "x velocity",
    "y velocity",     "z velocity",     "roll",           "pitch",          "platform heading",
    "wander angle",   "x acceleration", "y acceleration", "z acceleration", "x angular rate",
    "y angular rate", "z angular rate"};

std::string FormatTime(double t) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6f", t);
  return buffer;
}

}  // namespace

NavRecord NavRecordFromSbetFields(const double f[kSbetFieldsPerRecord]) {
  NavRecord r;
  r.time_gps_sow = f[0];
  r.position = Geodetic{f[1], f[2], f[3]};
  const double alpha = f[10];
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  r.velocity_ned_mps = Eigen::Vector3d(f[4] * ca - f[5] * sa, -f[4] * sa - f[5] * ca, -f[6]);
  r.roll_rad = f[7];
  r.pitch_rad = f[8];
  r.heading_rad = WrapAngleRad(f[9] - alpha);
  r.wander_rad = alpha;
  r.acceleration_body_mps2 = Eigen::Vector3d(f[11], f[12], f[13]);
  r.angular_rate_body_radps = Eigen::Vector3d(f[14], f[15], f[16]);
  return r;
}

void SbetFieldsFromNavRecord(const NavRecord& r, double f[kSbetFieldsPerRecord]) {
  f[0] = r.time_gps_sow;
  f[1] = r.position.latitude_rad;
  f[2] = r.position.longitude_rad;
  f[3] = r.position.height_m;
  f[4] = r.velocity_ned_mps.x();
  f[5] = -r.velocity_ned_mps.y();
  f[6] = -r.velocity_ned_mps.z();
  f[7] = r.roll_rad;
  f[8] = r.pitch_rad;
  f[9] = r.heading_rad;
  f[10] = 0.0;
  f[11] = r.acceleration_body_mps2.x();
  f[12] = r.acceleration_body_mps2.y();
  f[13] = r.acceleration_body_mps2.z();
  f[14] = r.angular_rate_body_radps.x();
  f[15] = r.angular_rate_body_radps.y();
  f[16] = r.angular_rate_body_radps.z();
}

SbetReader::SbetReader(const std::string& path) : path_(path) {
  file_.open(path, std::ios::binary);
  if (!file_) {
    throw Error(
        FileErrorMessage(path, std::string("cannot open SBET file: ") + std::strerror(errno)));
  }
  file_.seekg(0, std::ios::end);
  const std::streamoff size = file_.tellg();
  file_.seekg(0, std::ios::beg);
  if (size < 0) throw Error(FileErrorMessage(path, "cannot determine the SBET file's size"));
  const auto bytes = static_cast<std::uint64_t>(size);
  if (bytes == 0) throw Error(FileErrorMessage(path, 0, "empty SBET file (no records)"));
  const std::uint64_t remainder = bytes % kSbetRecordBytes;
  if (remainder != 0) {
    std::ostringstream problem;
    problem << "partial last SBET record: " << remainder << " of " << kSbetRecordBytes
            << " bytes (file size " << bytes << " is not a multiple of " << kSbetRecordBytes << ")";
    throw Error(FileErrorMessage(path, bytes - remainder, problem.str()));
  }
  record_count_ = bytes / kSbetRecordBytes;
}

SbetReader::~SbetReader() = default;

void SbetReader::FillBlock() {
  const std::uint64_t left = record_count_ - next_record_;
  block_records_ = static_cast<std::size_t>(std::min<std::uint64_t>(left, kBlockRecords));
  block_first_ = static_cast<std::size_t>(next_record_);
  block_.resize(block_records_ * kSbetFieldsPerRecord);
  file_.read(reinterpret_cast<char*>(block_.data()),
             static_cast<std::streamsize>(block_records_ * kSbetRecordBytes));
  if (static_cast<std::uint64_t>(file_.gcount()) != block_records_ * kSbetRecordBytes) {
    throw Error(FileErrorMessage(path_, next_record_ * kSbetRecordBytes,
                                 "read failed (file truncated while reading?)"));
  }
}

bool SbetReader::Next(NavRecord* record) {
  if (next_record_ >= record_count_) return false;
  if (next_record_ >= block_first_ + block_records_ || block_records_ == 0) FillBlock();
  const double* f = block_.data() + (next_record_ - block_first_) * kSbetFieldsPerRecord;
  const std::uint64_t offset = next_record_ * kSbetRecordBytes;
  for (int i = 0; i < kSbetFieldsPerRecord; ++i) {
    if (!std::isfinite(f[i])) {
      std::ostringstream problem;
      problem << "record " << next_record_ << ": " << kFieldNames[i] << " is not a finite number ("
              << f[i] << ")";
      throw Error(
          FileErrorMessage(path_, offset + 8 * static_cast<std::uint64_t>(i), problem.str()));
    }
  }
  if (std::abs(f[1]) > kPi / 2) {
    std::ostringstream problem;
    problem << "record " << next_record_ << ": latitude " << f[1]
            << " rad is outside [-pi/2, pi/2] (not radians?)";
    throw Error(FileErrorMessage(path_, offset + 8, problem.str()));
  }
  if (next_record_ > 0 && !(f[0] > previous_time_)) {
    std::ostringstream problem;
    problem << "record " << next_record_ << ": time " << FormatTime(f[0]) << " s "
            << (f[0] == previous_time_ ? "repeats" : "is earlier than")
            << " the previous record's time " << FormatTime(previous_time_)
            << " s (times must strictly increase)";
    if (previous_time_ - f[0] > 0.9 * kSecondsPerGpsWeek) {
      problem << "; this looks like a GPS week rollover (seconds of week restart at 0), which "
                 "is not supported: split the flight at the week boundary";
    }
    throw Error(FileErrorMessage(path_, offset, problem.str()));
  }
  previous_time_ = f[0];
  *record = NavRecordFromSbetFields(f);
  ++next_record_;
  return true;
}

double SbetReader::FractionRead() const {
  return record_count_ == 0
             ? 1.0
             : static_cast<double>(next_record_) / static_cast<double>(record_count_);
}

std::vector<NavRecord> ReadSbet(const std::string& path) {
  SbetReader reader(path);
  std::vector<NavRecord> records;
  records.reserve(static_cast<std::size_t>(reader.record_count()));
  NavRecord record;
  while (reader.Next(&record)) records.push_back(record);
  return records;
}

void WriteSbet(const std::string& path, const std::vector<NavRecord>& records) {
  for (std::size_t i = 0; i < records.size(); ++i) {
    const double t = records[i].time_gps_sow;
    if (!std::isfinite(t) || (i > 0 && !(t > records[i - 1].time_gps_sow))) {
      throw Error(FileErrorMessage(path, "cannot write SBET: record " + std::to_string(i) +
                                             " has time " + FormatTime(t) +
                                             " s; times must be finite and strictly increasing"));
    }
  }
  const std::string temporary = path + ".tmp-write";
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr) {
    throw Error(FileErrorMessage(path, std::string("cannot create: ") + std::strerror(errno)));
  }
  std::vector<double> block;
  block.reserve(kBlockRecords * kSbetFieldsPerRecord);
  bool ok = true;
  for (std::size_t first = 0; first < records.size() && ok; first += kBlockRecords) {
    const std::size_t n = std::min(kBlockRecords, records.size() - first);
    block.resize(n * kSbetFieldsPerRecord);
    for (std::size_t i = 0; i < n; ++i) {
      SbetFieldsFromNavRecord(records[first + i], block.data() + i * kSbetFieldsPerRecord);
    }
    ok = std::fwrite(block.data(), kSbetRecordBytes, n, file) == n;
  }
  ok = (std::fflush(file) == 0) && ok;
  ok = (std::fclose(file) == 0) && ok;
  if (!ok || std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    throw Error(FileErrorMessage(path, "cannot write SBET file: " + reason));
  }
}

}  // namespace boresight

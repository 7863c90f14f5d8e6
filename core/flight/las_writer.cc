#include "core/flight/las_writer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

constexpr std::size_t kHeaderBytes = 375;
constexpr std::size_t kVlrHeaderBytes = 54;
constexpr std::size_t kRecordBytes = 30;
constexpr std::size_t kRecordsPerFlush = 1 << 15;

template <typename T>
void Put(char* bytes, std::size_t offset, T value) {
  std::memcpy(bytes + offset, &value, sizeof(T));
}

void PutString(char* bytes, std::size_t offset, std::size_t size, const std::string& text) {
  std::memcpy(bytes + offset, text.data(), std::min(size, text.size()));
}

}  // namespace

LasWriter::LasWriter(const std::string& path, const LasWriteOptions& options)
    : path_(path), options_(options), wkt_(options.crs.Wkt()) {
  for (int a = 0; a < 3; ++a) {
    if (!(options.scale[a] > 0) || !std::isfinite(options.scale[a])) {
      throw Error(FileErrorMessage(path, "LAS scale must be a positive finite number"));
    }
  }
  min_.setConstant(std::numeric_limits<double>::infinity());
  max_.setConstant(-std::numeric_limits<double>::infinity());
  file_ = std::make_unique<AtomicFileStream>(path);
  const std::size_t wkt_bytes = wkt_.size() + 1;  // null-terminated
  point_data_offset_ = static_cast<std::uint32_t>(kHeaderBytes + kVlrHeaderBytes + wkt_bytes);
  std::vector<char> head(point_data_offset_, '\0');  // the header is completed by Commit()
  char* v = head.data() + kHeaderBytes;
  PutString(v, 2, 16, "LASF_Projection");
  Put<std::uint16_t>(v, 18, 2112);
  Put<std::uint16_t>(v, 20, static_cast<std::uint16_t>(wkt_bytes));
  PutString(v, 22, 32, "OGC COORDINATE SYSTEM WKT");
  std::memcpy(v + kVlrHeaderBytes, wkt_.data(), wkt_.size());
  file_->Write(head.data(), head.size());
  records_.reserve(kRecordsPerFlush * kRecordBytes);
}

LasWriter::~LasWriter() = default;

void LasWriter::Write(const LasPoint& p) {
  if (!have_offset_) {
    for (int a = 0; a < 3; ++a) {
      const double unit = options_.crs.kind() == Crs::Kind::kGeographic && a < 2 ? 1.0 : 1000.0;
      offset_[a] = std::round(p.position[a] / unit) * unit;
    }
    have_offset_ = true;
  }
  const std::size_t at = records_.size();
  records_.resize(at + kRecordBytes, '\0');
  char* r = records_.data() + at;
  for (int a = 0; a < 3; ++a) {
    const double counts = std::round((p.position[a] - offset_[a]) / options_.scale[a]);
    if (!(std::abs(counts) <= 2147483647.0)) {
      throw Error(FileErrorMessage(path_, "point " + std::to_string(count_) + ": coordinate " +
                                              std::to_string(p.position[a]) +
                                              " is not representable with scale " +
                                              std::to_string(options_.scale[a]) +
                                              " around offset " + std::to_string(offset_[a])));
    }
    Put<std::int32_t>(r, 4 * a, static_cast<std::int32_t>(counts));
    const double stored = counts * options_.scale[a] + offset_[a];
    min_[a] = std::min(min_[a], stored);
    max_[a] = std::max(max_[a], stored);
  }
  Put<std::uint16_t>(r, 12, p.intensity);
  const int return_number = std::clamp<int>(p.return_number, 1, 15);
  const int returns = std::clamp<int>(p.number_of_returns, return_number, 15);
  r[14] = static_cast<char>(return_number | (returns << 4));
  r[16] = static_cast<char>(p.classification);
  r[17] = static_cast<char>(p.user_data);
  const double angle = std::clamp(std::round(p.scan_angle_deg / 0.006), -30000.0, 30000.0);
  Put<std::int16_t>(r, 18, static_cast<std::int16_t>(angle));
  Put<std::uint16_t>(r, 20, p.point_source_id);
  Put<double>(r, 22, p.gps_time);
  ++by_return_[return_number - 1];
  ++count_;
  if (records_.size() >= kRecordsPerFlush * kRecordBytes) FlushRecords();
}

void LasWriter::FlushRecords() {
  file_->Write(records_.data(), records_.size());
  records_.clear();
}

void LasWriter::Commit() {
  FlushRecords();
  char h[kHeaderBytes] = {};
  std::memcpy(h, "LASF", 4);
  Put<std::uint16_t>(h, 4, options_.file_source_id);
  Put<std::uint16_t>(h, 6, 0x10);  // WKT CRS; GPS time: seconds of the week
  h[24] = 1;
  h[25] = 4;
  PutString(h, 26, 32, options_.system_identifier);
  PutString(h, 58, 32, options_.generating_software);
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  Put<std::uint16_t>(h, 90, static_cast<std::uint16_t>(utc.tm_yday + 1));
  Put<std::uint16_t>(h, 92, static_cast<std::uint16_t>(utc.tm_year + 1900));
  Put<std::uint16_t>(h, 94, kHeaderBytes);
  Put<std::uint32_t>(h, 96, point_data_offset_);
  Put<std::uint32_t>(h, 100, 1);
  h[104] = 6;
  Put<std::uint16_t>(h, 105, kRecordBytes);
  // Legacy counts stay 0: point format 6 keeps its counts in the 64-bit fields only.
  for (int a = 0; a < 3; ++a) {
    Put<double>(h, 131 + 8 * a, options_.scale[a]);
    Put<double>(h, 155 + 8 * a, offset_[a]);
    Put<double>(h, 179 + 16 * a, count_ > 0 ? max_[a] : 0.0);
    Put<double>(h, 187 + 16 * a, count_ > 0 ? min_[a] : 0.0);
  }
  Put<std::uint64_t>(h, 247, count_);
  for (int i = 0; i < 15; ++i) Put<std::uint64_t>(h, 255 + 8 * i, by_return_[i]);
  file_->WriteAt(0, h, kHeaderBytes);
  file_->Commit();
}

}  // namespace boresight

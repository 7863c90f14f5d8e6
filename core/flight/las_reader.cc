#include "core/flight/las_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/util/error.h"

namespace boresight {
namespace {

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "LAS I/O assumes a little-endian host"
#endif

template <typename T>
T Get(const char* bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes + offset, sizeof(T));
  return value;
}

std::string FixedString(const char* bytes, std::size_t size) {
  std::string s(bytes, size);
  const std::size_t end = s.find('\0');
  if (end != std::string::npos) s.resize(end);
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// Minimum record size per supported point format.
int MinimumRecordLength(int format) {
  switch (format) {
    case 0:
      return 20;
    case 1:
      return 28;
    case 2:
      return 26;
    case 3:
      return 34;
    case 6:
      return 30;
    default:
      return -1;
  }
}

constexpr std::size_t kHeaderBytes12 = 227;
constexpr std::size_t kHeaderBytes14 = 375;

}  // namespace

LasReader::LasReader(const std::string& path) : path_(path) {
  file_.open(path, std::ios::binary);
  if (!file_) {
    throw Error(
        FileErrorMessage(path, std::string("cannot open LAS file: ") + std::strerror(errno)));
  }
  file_.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::uint64_t>(file_.tellg());
  file_.seekg(0, std::ios::beg);
  char h[kHeaderBytes14] = {};
  file_.read(h, static_cast<std::streamsize>(std::min<std::uint64_t>(file_size, kHeaderBytes14)));
  if (file_size < kHeaderBytes12) {
    throw Error(FileErrorMessage(path, file_size,
                                 "file too short for a LAS header (" + std::to_string(file_size) +
                                     " of at least 227 bytes)"));
  }
  file_.clear();
  if (std::memcmp(h, "LASF", 4) != 0) {
    throw Error(FileErrorMessage(path, 0, "not a LAS file (signature is not \"LASF\")"));
  }
  LasHeader& hd = header_;
  hd.global_encoding = Get<std::uint16_t>(h, 6);
  hd.version_major = static_cast<unsigned char>(h[24]);
  hd.version_minor = static_cast<unsigned char>(h[25]);
  if (hd.version_major != 1 || hd.version_minor < 2 || hd.version_minor > 4) {
    throw Error(FileErrorMessage(path, 24,
                                 "unsupported LAS version " + std::to_string(hd.version_major) +
                                     "." + std::to_string(hd.version_minor) +
                                     " (1.2, 1.3 and 1.4 are read)"));
  }
  hd.system_identifier = FixedString(h + 26, 32);
  hd.generating_software = FixedString(h + 58, 32);
  hd.header_size = Get<std::uint16_t>(h, 94);
  hd.offset_to_point_data = Get<std::uint32_t>(h, 96);
  hd.number_of_vlrs = Get<std::uint32_t>(h, 100);
  const int raw_format = static_cast<unsigned char>(h[104]);
  hd.point_record_length = Get<std::uint16_t>(h, 105);
  const std::uint32_t legacy_count = Get<std::uint32_t>(h, 107);
  for (int i = 0; i < 3; ++i) {
    hd.scale[i] = Get<double>(h, 131 + 8 * i);
    hd.offset[i] = Get<double>(h, 155 + 8 * i);
    hd.max[i] = Get<double>(h, 179 + 16 * i);
    hd.min[i] = Get<double>(h, 187 + 16 * i);
  }
  const std::size_t minimum_header = hd.version_minor == 4 ? kHeaderBytes14 : kHeaderBytes12;
  if (hd.header_size < minimum_header) {
    throw Error(FileErrorMessage(path, 94,
                                 "header size " + std::to_string(hd.header_size) +
                                     " is less than the " + std::to_string(minimum_header) +
                                     " bytes of a LAS 1." + std::to_string(hd.version_minor) +
                                     " header"));
  }
  hd.point_count = legacy_count;
  if (hd.version_minor == 4) {
    const std::uint64_t count64 = Get<std::uint64_t>(h, 247);
    if (legacy_count == 0 || count64 != 0) hd.point_count = count64;
  }
  if (raw_format & 0xC0) {
    throw Error(FileErrorMessage(path, 104,
                                 "compressed point data (LAZ) is not supported; decompress it to "
                                 "LAS first (e.g. with laszip or PDAL)"));
  }
  hd.point_format = raw_format;
  const int minimum_length = MinimumRecordLength(raw_format);
  if (minimum_length < 0) {
    throw Error(FileErrorMessage(path, 104,
                                 "unsupported point data format " + std::to_string(raw_format) +
                                     " (0, 1, 2, 3 and 6 are read)"));
  }
  if (hd.point_record_length < minimum_length) {
    throw Error(FileErrorMessage(path, 105,
                                 "point record length " + std::to_string(hd.point_record_length) +
                                     " is shorter than format " + std::to_string(raw_format) +
                                     "'s " + std::to_string(minimum_length) + " bytes"));
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(hd.scale[i]) || hd.scale[i] == 0.0 || !std::isfinite(hd.offset[i])) {
      throw Error(
          FileErrorMessage(path, 131 + 8 * static_cast<std::uint64_t>(i),
                           "scale/offset of axis " + std::to_string(i) + " is zero or not finite"));
    }
  }
  if (hd.offset_to_point_data < hd.header_size || hd.offset_to_point_data > file_size) {
    throw Error(FileErrorMessage(path, 96,
                                 "offset to point data " + std::to_string(hd.offset_to_point_data) +
                                     " is outside the file (header " +
                                     std::to_string(hd.header_size) + " bytes, file " +
                                     std::to_string(file_size) + " bytes)"));
  }
  const std::uint64_t available = (file_size - hd.offset_to_point_data) / hd.point_record_length;
  if (available < hd.point_count) {
    std::ostringstream problem;
    problem << "truncated point data: the header announces " << hd.point_count
            << " points, the file holds " << available << " complete records";
    throw Error(FileErrorMessage(path, hd.offset_to_point_data + available * hd.point_record_length,
                                 problem.str()));
  }
  file_.seekg(hd.offset_to_point_data, std::ios::beg);
}

bool LasReader::ReadBatch(std::vector<LasPoint>* batch, std::size_t max_points) {
  batch->clear();
  const std::uint64_t left = header_.point_count - points_read_;
  const std::size_t n =
      static_cast<std::size_t>(std::min<std::uint64_t>(left, std::max<std::size_t>(max_points, 1)));
  if (n == 0) return false;
  const std::size_t length = header_.point_record_length;
  buffer_.resize(n * length);
  const std::uint64_t offset = header_.offset_to_point_data + points_read_ * length;
  file_.read(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  if (static_cast<std::size_t>(file_.gcount()) != buffer_.size()) {
    throw Error(FileErrorMessage(path_, offset, "read failed (file truncated while reading?)"));
  }
  batch->resize(n);
  const int format = header_.point_format;
  for (std::size_t i = 0; i < n; ++i) {
    const char* r = buffer_.data() + i * length;
    LasPoint& p = (*batch)[i];
    for (int a = 0; a < 3; ++a) {
      p.position[a] =
          static_cast<double>(Get<std::int32_t>(r, 4 * a)) * header_.scale[a] + header_.offset[a];
    }
    p.intensity = Get<std::uint16_t>(r, 12);
    const auto flags = static_cast<unsigned char>(r[14]);
    if (format == 6) {
      p.return_number = flags & 0x0F;
      p.number_of_returns = flags >> 4;
      p.classification = static_cast<unsigned char>(r[16]);
      p.scan_angle_deg = 0.006f * static_cast<float>(Get<std::int16_t>(r, 18));
      p.point_source_id = Get<std::uint16_t>(r, 20);
      p.gps_time = Get<double>(r, 22);
    } else {
      p.return_number = flags & 0x07;
      p.number_of_returns = (flags >> 3) & 0x07;
      p.classification = static_cast<unsigned char>(r[15]) & 0x1F;
      p.scan_angle_deg = static_cast<float>(static_cast<signed char>(r[16]));
      p.point_source_id = Get<std::uint16_t>(r, 18);
      p.gps_time = (format == 1 || format == 3) ? Get<double>(r, 20) : 0.0;
    }
    if (header_.has_gps_time() && !std::isfinite(p.gps_time)) {
      throw Error(FileErrorMessage(
          path_, offset + i * length + (format == 6 ? 22 : 20),
          "point " + std::to_string(points_read_ + i) + ": GPS time is not a finite number"));
    }
  }
  points_read_ += n;
  return true;
}

double LasReader::FractionRead() const {
  return header_.point_count == 0
             ? 1.0
             : static_cast<double>(points_read_) / static_cast<double>(header_.point_count);
}

std::vector<LasPoint> ReadLasPoints(const std::string& path, LasHeader* header) {
  LasReader reader(path);
  if (header != nullptr) *header = reader.header();
  std::vector<LasPoint> points;
  points.reserve(static_cast<std::size_t>(reader.header().point_count));
  std::vector<LasPoint> batch;
  while (reader.ReadBatch(&batch)) points.insert(points.end(), batch.begin(), batch.end());
  return points;
}

}  // namespace boresight

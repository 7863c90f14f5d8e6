#include "core/flight/las_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "core/geometry/crs.h"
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
  static const int kLength[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  return format >= 0 && format <= 10 ? kLength[format] : -1;
}

// The WGS 84 ellipsoid's numbers as GeoTIFF states them.
bool IsWgs84Ellipsoid(double semi_major_m, double inverse_flattening) {
  return std::abs(semi_major_m - 6378137.0) < 1e-3 &&
         std::abs(inverse_flattening - 298.257223563) < 1e-6;
}

// The CRS of GeoTIFF keys (GeoKeyDirectoryTag 34735, GeoDoubleParamsTag 34736): sets
// header->crs_epsg, or crs_problem for a CRS stated but not converted.
void CrsFromGeoKeys(const std::string& directory, const std::string& doubles, LasHeader* header) {
  const std::size_t n_shorts = directory.size() / 2;
  if (n_shorts < 4) return;
  auto key_at = [&](std::size_t i) { return Get<std::uint16_t>(directory.data(), 2 * i); };
  const std::size_t keys = std::min<std::size_t>(key_at(3), (n_shorts - 4) / 4);
  auto value = [&](std::uint16_t id, double* number) -> bool {
    for (std::size_t k = 0; k < keys; ++k) {
      const std::size_t e = 4 + 4 * k;
      if (key_at(e) != id) continue;
      const std::uint16_t location = key_at(e + 1), index = key_at(e + 3);
      if (location == 0) {
        *number = index;
        return true;
      }
      if (location == 34736 && (index + 1) * 8 <= doubles.size()) {
        *number = Get<double>(doubles.data(), index * 8u);
        return true;
      }
      return false;
    }
    return false;
  };
  // A code key is a SHORT; one read from the doubles table that is not a whole number in
  // 0..65535 becomes -1, a code no CRS has.
  auto code = [&](std::uint16_t id, int* number) -> bool {
    double v = 0;
    if (!value(id, &v)) return false;
    *number =
        (std::isfinite(v) && v >= 0 && v <= 65535 && v == std::floor(v)) ? static_cast<int>(v) : -1;
    return true;
  };
  int model = 0, projected = 0, projection = 0, geographic = 0, datum = 0, ellipsoid = 0,
      vertical = 0;
  double semi_major = 0, inverse_flattening = 0;
  const bool has_model = code(1024, &model);
  const bool has_projected = code(3072, &projected);
  code(3074, &projection);
  const bool has_geographic = code(2048, &geographic);
  code(2050, &datum);
  code(2056, &ellipsoid);
  value(2057, &semi_major);
  value(2059, &inverse_flattening);
  const bool has_vertical = code(4096, &vertical);
  header->crs_source = "GeoTIFF keys";
  const bool wgs84 = (has_geographic && (geographic == 4326 || geographic == 4979)) ||
                     datum == 6326 || ellipsoid == 7030 ||
                     IsWgs84Ellipsoid(semi_major, inverse_flattening) ||
                     (!has_geographic && datum == 0 && ellipsoid == 0 && semi_major == 0);
  if (has_vertical && vertical != 32767 && vertical != 5030 && vertical != 4979) {
    header->crs_problem =
        "vertical CRS EPSG:" + std::to_string(vertical) + " (only ellipsoidal heights are read)";
    return;
  }
  int epsg = 0;
  if ((has_model && model == 3) || (!has_model && has_geographic && geographic == 4978)) {
    epsg = 4978;
  } else if (has_projected && projected != 32767) {
    epsg = projected;
  } else if (has_projected || (has_model && model == 1)) {
    const int p = projection;  // 160zz: UTM zone zz north, 161zz: south
    if (p >= 16001 && p <= 16060 && wgs84) epsg = 32600 + p - 16000;
    if (p >= 16101 && p <= 16160 && wgs84) epsg = 32700 + p - 16100;
    if (epsg == 0) {
      header->crs_problem = "a user-defined projected CRS (projection code " + std::to_string(p) +
                            (wgs84 ? "" : ", not on WGS 84") + ")";
      return;
    }
  } else if (has_geographic) {
    epsg = geographic == 32767 && wgs84 ? 4326 : geographic;
  } else {
    header->crs_source.clear();
    return;
  }
  if (!Crs::IsSupportedEpsg(epsg)) {
    header->crs_problem = "EPSG:" + std::to_string(epsg);
    return;
  }
  header->crs_epsg = epsg;
}

// The CRS of an OGC WKT: the outermost EPSG authority (the last one in the text).
void CrsFromWkt(const std::string& wkt, LasHeader* header) {
  header->wkt = wkt;
  header->crs_source = "WKT VLR";
  int epsg = 0;
  for (const std::string& tag :
       {std::string("AUTHORITY[\"EPSG\",\""), std::string("ID[\"EPSG\",")}) {
    const std::size_t at = wkt.rfind(tag);
    if (at == std::string::npos) continue;
    const int code = std::atoi(wkt.c_str() + at + tag.size());
    if (code > 0) epsg = code;
    break;
  }
  if (epsg == 0) {
    header->crs_problem = "a WKT without an EPSG code (" + wkt.substr(0, 60) + "...)";
  } else if (!Crs::IsSupportedEpsg(epsg)) {
    header->crs_problem = "EPSG:" + std::to_string(epsg) + " (" + wkt.substr(0, 60) + "...)";
  } else {
    header->crs_epsg = epsg;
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
  if (hd.version_minor >= 3) hd.start_of_waveform_data = Get<std::uint64_t>(h, 227);
  if (hd.version_minor == 4) {
    hd.start_of_first_evlr = Get<std::uint64_t>(h, 235);
    hd.number_of_evlrs = Get<std::uint32_t>(h, 243);
    const std::uint64_t count64 = Get<std::uint64_t>(h, 247);
    if (legacy_count != 0 && count64 != 0 && legacy_count != count64) {
      throw Error(
          FileErrorMessage(path, 107,
                           "wrong point count: the legacy count " + std::to_string(legacy_count) +
                               " disagrees with the 64-bit count " + std::to_string(count64)));
    }
    if (legacy_count == 0 || count64 != 0) hd.point_count = count64;
  }
  if (raw_format & 0xC0) {
    throw Error(FileErrorMessage(
        path, 104,
        "compressed point data (LAZ) is not supported; decompress it to LAS first, e.g. "
        "'laszip -i FILE.laz -o FILE.las' or 'pdal translate FILE.laz FILE.las'"));
  }
  hd.point_format = raw_format;
  const int minimum_length = MinimumRecordLength(raw_format);
  if (minimum_length < 0) {
    throw Error(FileErrorMessage(path, 104,
                                 "unsupported point data format " + std::to_string(raw_format) +
                                     " (formats 0 to 10 are read)"));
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
  // The point data ends at the waveform data or the first EVLR when they follow it.
  std::uint64_t data_end = file_size;
  for (std::uint64_t next : {hd.start_of_waveform_data, hd.start_of_first_evlr}) {
    if (next > hd.offset_to_point_data && next < data_end) data_end = next;
  }
  const std::uint64_t data_bytes = data_end - hd.offset_to_point_data;
  const std::uint64_t available = data_bytes / hd.point_record_length;
  if (available < hd.point_count) {
    std::ostringstream problem;
    problem << "truncated point data: the header announces " << hd.point_count
            << " points, the file holds " << available << " complete records";
    throw Error(FileErrorMessage(path, hd.offset_to_point_data + available * hd.point_record_length,
                                 problem.str()));
  }
  if (data_bytes != hd.point_count * hd.point_record_length) {
    std::ostringstream problem;
    problem << "wrong point count: the header announces " << hd.point_count
            << " points but the point data holds " << data_bytes << " bytes (" << available
            << " records of " << hd.point_record_length << " bytes"
            << (data_bytes % hd.point_record_length != 0 ? " and a partial one" : "") << ")";
    throw Error(FileErrorMessage(
        path, hd.offset_to_point_data + hd.point_count * hd.point_record_length, problem.str()));
  }
  ReadVariableLengthRecords(file_size);
  file_.clear();
  file_.seekg(hd.offset_to_point_data, std::ios::beg);
}

void LasReader::ReadVariableLengthRecords(std::uint64_t file_size) {
  LasHeader& hd = header_;
  std::string geo_keys, geo_doubles, wkt;
  auto take = [&](const std::string& user_id, std::uint16_t record_id, std::string data) {
    if (user_id != "LASF_Projection") return;
    if (record_id == 34735) geo_keys = std::move(data);
    if (record_id == 34736) geo_doubles = std::move(data);
    if (record_id == 2112) wkt = std::move(data);
  };
  std::uint64_t at = hd.header_size;
  for (std::uint32_t i = 0; i < hd.number_of_vlrs; ++i) {
    char v[54];
    file_.seekg(static_cast<std::streamoff>(at));
    if (at + 54 > hd.offset_to_point_data || !file_.read(v, 54)) {
      throw Error(FileErrorMessage(path_, at,
                                   "variable length record " + std::to_string(i) + " of " +
                                       std::to_string(hd.number_of_vlrs) +
                                       " runs into the point data"));
    }
    const std::uint16_t length = Get<std::uint16_t>(v, 20);
    if (at + 54 + length > hd.offset_to_point_data) {
      throw Error(FileErrorMessage(path_, at + 20,
                                   "variable length record " + std::to_string(i) + " (" +
                                       std::to_string(length) +
                                       " bytes) runs into the point data"));
    }
    std::string data(length, '\0');
    file_.read(data.data(), length);
    take(FixedString(v + 2, 16), Get<std::uint16_t>(v, 18), std::move(data));
    at += 54 + length;
  }
  if (hd.version_minor == 4 && hd.start_of_first_evlr > 0) {
    at = hd.start_of_first_evlr;
    for (std::uint32_t i = 0; i < hd.number_of_evlrs; ++i) {
      char v[60];
      file_.clear();
      file_.seekg(static_cast<std::streamoff>(at));
      if (at + 60 > file_size || !file_.read(v, 60)) {
        throw Error(FileErrorMessage(path_, at,
                                     "extended variable length record " + std::to_string(i) +
                                         " is cut off by the end of the file"));
      }
      const std::uint64_t length = Get<std::uint64_t>(v, 20);
      if (length > file_size - at - 60) {
        throw Error(FileErrorMessage(path_, at + 20,
                                     "extended variable length record " + std::to_string(i) +
                                         " is longer than the rest of the file"));
      }
      const std::string user_id = FixedString(v + 2, 16);
      const std::uint16_t record_id = Get<std::uint16_t>(v, 18);
      if (user_id == "LASF_Projection" && length < (1u << 20)) {
        std::string data(static_cast<std::size_t>(length), '\0');
        file_.read(data.data(), static_cast<std::streamsize>(length));
        take(user_id, record_id, std::move(data));
      }
      at += 60 + length;
    }
  }
  const bool wkt_flag = (hd.global_encoding & 0x10u) != 0;
  while (!wkt.empty() && (wkt.back() == '\0' || wkt.back() == ' ')) wkt.pop_back();
  if (!wkt.empty() && (wkt_flag || geo_keys.empty())) {
    CrsFromWkt(wkt, &hd);
  } else if (!geo_keys.empty()) {
    CrsFromGeoKeys(geo_keys, geo_doubles, &hd);
  }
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
    p.user_data = static_cast<unsigned char>(r[17]);
    if (format >= 6) {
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
      p.gps_time = header_.has_gps_time() ? Get<double>(r, 20) : 0.0;
    }
    if (header_.has_gps_time() && !std::isfinite(p.gps_time)) {
      throw Error(FileErrorMessage(
          path_, offset + i * length + (format >= 6 ? 22 : 20),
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

#pragma once
// Uncompressed ASPRS LAS 1.2 - 1.4 point clouds, point data record formats 0 - 10 (the
// waveform packets of formats 4, 5, 9 and 10 are not read; their point records are).
//
// LAS points are georeferenced (projected or ECEF coordinates, as the file's CRS VLRs say);
// with the trajectory and the extrinsics used to make them they can be taken back to the
// body or sensor frame, which is how real LAS data checks the georeferencing chain.
// Coordinates are scaled: X = record_x * scale_x + offset_x (likewise Y, Z).
// GPS time (formats 1, 3, 6) is either GPS seconds of the week (global encoding bit 0 clear)
// or "adjusted standard GPS time" = GPS seconds since 1980-01-06 minus 1e9 (bit 0 set).
// The coordinate reference system comes from the WKT VLR (LAS 1.4 with global encoding bit 4)
// or the GeoTIFF keys (LASF_Projection 34735, with 34736/34737); see LasHeader::crs_epsg.
// LAZ (compressed) files are rejected with an error saying how to decompress them.
//
// Errors: bad signature, unsupported version/format, inconsistent header, a point count that
// does not match the point data (truncated, or more records than announced) -> boresight::Error
// naming the file, the byte offset and the problem.

#include <Eigen/Core>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace boresight {

struct LasHeader {
  int version_major = 1;
  int version_minor = 2;
  std::uint16_t global_encoding = 0;
  std::string system_identifier;
  std::string generating_software;
  std::uint16_t header_size = 0;           // bytes
  std::uint32_t offset_to_point_data = 0;  // bytes from the file's start
  std::uint32_t number_of_vlrs = 0;
  int point_format = 0;                   // 0 - 10
  std::uint16_t point_record_length = 0;  // bytes, >= the format's size (extra bytes allowed)
  std::uint64_t point_count = 0;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // as stored in the header
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  std::uint64_t start_of_waveform_data = 0;  // LAS 1.3+, bytes; 0 = none
  std::uint64_t start_of_first_evlr = 0;     // LAS 1.4, bytes; 0 = none
  std::uint32_t number_of_evlrs = 0;
  // The CRS the file states: EPSG code (0 = none stated), where it was found ("GeoTIFF keys",
  // "WKT VLR") and, when a CRS is stated but not one boresight converts, what it is
  // (crs_epsg then 0).
  int crs_epsg = 0;
  std::string crs_source;
  std::string crs_problem;
  std::string wkt;  // the WKT VLR's text, when present

  bool has_gps_time() const { return point_format != 0 && point_format != 2; }
  // GPS time is "adjusted standard GPS time" (global encoding bit 0) rather than seconds of
  // the GPS week.
  bool adjusted_standard_gps_time() const { return (global_encoding & 1u) != 0; }
};

struct LasPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // file CRS, scaled, m
  double gps_time = 0.0;  // as stored (see LasHeader); 0 when the format has no time
  std::uint16_t intensity = 0;
  std::uint8_t return_number = 0;
  std::uint8_t number_of_returns = 0;
  std::uint8_t classification = 0;
  float scan_angle_deg = 0.0f;  // formats 0-5: the integer "scan angle rank"; 6-10: 0.006 deg units
  std::uint16_t point_source_id = 0;
  std::uint8_t user_data = 0;
};

// Streaming LAS reader: holds one batch of point records, not the file.
class LasReader {
 public:
  // Reads and checks the header. Throws Error.
  explicit LasReader(const std::string& path);

  const LasHeader& header() const { return header_; }
  const std::string& path() const { return path_; }

  // Clears `batch` and decodes up to `max_points` next points. False at the end (batch then
  // empty). Throws Error naming the file and byte offset for unreadable data.
  bool ReadBatch(std::vector<LasPoint>* batch, std::size_t max_points = 65536);

  std::uint64_t points_read() const { return points_read_; }
  double FractionRead() const;

 private:
  void ReadVariableLengthRecords(std::uint64_t file_size);
  std::string path_;
  std::ifstream file_;
  LasHeader header_;
  std::uint64_t points_read_ = 0;
  std::vector<char> buffer_;
};

// Reads every point of a LAS file. Throws Error.
std::vector<LasPoint> ReadLasPoints(const std::string& path, LasHeader* header = nullptr);

}  // namespace boresight

#pragma once
// Writing ASPRS LAS 1.4 files, point data record format 6 (30 bytes: X, Y, Z, intensity,
// returns, classification, user data, scan angle in 0.006 deg, point source id, GPS time),
// with the CRS as an OGC WKT VLR (global encoding bit 4). GPS time is written as GPS seconds
// of the week (global encoding bit 0 clear). The file is streamed and appears under its name
// only when Commit() completes it (AtomicFileStream, core/util/atomic_file.h).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/flight/las_reader.h"
#include "core/geometry/crs.h"

namespace boresight {

class AtomicFileStream;

struct LasWriteOptions {
  Crs crs;                                                   // of the positions written
  Eigen::Vector3d scale = Eigen::Vector3d::Constant(0.001);  // m per count (deg for geographic)
  std::string system_identifier = "boresight";
  std::string generating_software = "boresight";
  std::uint16_t file_source_id = 0;  // e.g. the flight line
};

class LasWriter {
 public:
  // Creates the temporary file. Throws Error naming `path`.
  LasWriter(const std::string& path, const LasWriteOptions& options);
  ~LasWriter();  // an uncommitted file is removed
  LasWriter(const LasWriter&) = delete;
  LasWriter& operator=(const LasWriter&) = delete;

  // Appends a point (position in options.crs, gps_time in GPS seconds of week). The offset is
  // fixed by the first point (rounded to 1 km); a coordinate the scale cannot hold around it
  // throws Error.
  void Write(const LasPoint& point);
  // Completes the header (counts, bounds, returns) and renames the file into place.
  void Commit();
  std::uint64_t points() const { return count_; }
  const std::string& path() const { return path_; }

 private:
  void FlushRecords();
  std::string path_;
  LasWriteOptions options_;
  std::unique_ptr<AtomicFileStream> file_;
  std::string wkt_;
  std::uint32_t point_data_offset_ = 0;
  bool have_offset_ = false;
  Eigen::Vector3d offset_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d min_, max_;
  std::uint64_t count_ = 0;
  std::array<std::uint64_t, 15> by_return_{};
  std::vector<char> records_;
};

}  // namespace boresight

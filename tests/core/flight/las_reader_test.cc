#include "core/flight/las_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <GeographicLib/UTMUPS.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "core/geometry/geodesy.h"
#include "core/nav/sbet.h"
#include "core/nav/trajectory.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kLeeward = std::string(BORESIGHT_REAL_DATA_DIR) + "/leeward-aerial/";

std::string ErrorOf(const std::string& path) {
  try {
    ReadLasPoints(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

// A copy of the real file with some bytes changed.
std::string PatchedCopy(const std::string& name, std::size_t offset, const std::string& bytes,
                        std::size_t truncate_to = 0) {
  std::string data = ReadWholeFile(kLeeward + "points.las");
  data.replace(offset, bytes.size(), bytes);
  if (truncate_to > 0) data.resize(truncate_to);
  std::ofstream(name, std::ios::binary).write(data.data(), static_cast<long>(data.size()));
  return name;
}

Geodetic GeodeticFromUtm(int zone, const Eigen::Vector3d& utm) {
  double lat_deg, lon_deg;
  GeographicLib::UTMUPS::Reverse(zone, true, utm.x(), utm.y(), lat_deg, lon_deg);
  return Geodetic{DegToRad(lat_deg), DegToRad(lon_deg), utm.z()};
}

// Header facts from the sample's SOURCE.txt: LAS 1.2, point format 3, 1325 points, GPS time
// 400825.105690 .. 400825.899465 (seconds of the GPS week); first record from leeward's
// unit tests: time 400825.80571932 at (320000.34, 4181319.35, 2687.59).
TEST(LasReaderTest, ReadsLeewardHeaderAndFirstPoint) {
  LasHeader header;
  const std::vector<LasPoint> points = ReadLasPoints(kLeeward + "points.las", &header);
  EXPECT_EQ(header.version_major, 1);
  EXPECT_EQ(header.version_minor, 2);
  EXPECT_EQ(header.point_format, 3);
  EXPECT_EQ(header.point_count, 1325u);
  EXPECT_FALSE(header.adjusted_standard_gps_time());
  EXPECT_THAT(header.generating_software, HasSubstr("PDAL"));
  ASSERT_EQ(points.size(), 1325u);
  EXPECT_DOUBLE_EQ(points[0].gps_time, 400825.80571932);
  EXPECT_NEAR(points[0].position.x(), 320000.34, 1e-9);
  EXPECT_NEAR(points[0].position.y(), 4181319.35, 1e-9);
  EXPECT_NEAR(points[0].position.z(), 2687.59, 1e-9);
  double t_min = 1e300, t_max = -1e300;
  for (const LasPoint& p : points) {
    t_min = std::min(t_min, p.gps_time);
    t_max = std::max(t_max, p.gps_time);
    ASSERT_GE(p.scan_angle_deg, -30.0f);
    ASSERT_LE(p.scan_angle_deg, 29.0f);
    ASSERT_LE(p.position.x(), header.max.x() + 0.01);
    ASSERT_GE(p.position.x(), header.min.x() - 0.01);
  }
  EXPECT_NEAR(t_min, 400825.105690, 1e-6);
  EXPECT_NEAR(t_max, 400825.899465, 1e-6);
}

// points_ecef.las holds the same points converted to ECEF by PDAL (PROJ). Our chain
// (GeographicLib UTM zone 11 N -> geodetic -> ECEF) must agree with it to the files'
// 1 cm resolution.
TEST(LasReaderTest, UtmAndEcefFilesAgreeThroughGeographicLib) {
  const std::vector<LasPoint> utm = ReadLasPoints(kLeeward + "points.las");
  const std::vector<LasPoint> ecef = ReadLasPoints(kLeeward + "points_ecef.las");
  ASSERT_EQ(utm.size(), ecef.size());
  double max_error_m = 0.0;
  for (std::size_t i = 0; i < utm.size(); ++i) {
    ASSERT_EQ(utm[i].gps_time, ecef[i].gps_time);
    const Eigen::Vector3d ours = EcefFromGeodetic(GeodeticFromUtm(11, utm[i].position));
    max_error_m = std::max(max_error_m, (ours - ecef[i].position).norm());
  }
  EXPECT_LT(max_error_m, 0.02);
}

// The whole georeferencing chain on real data, inverted: LAS point (UTM) -> geodetic ->
// local ENU -> body frame through the interpolated SBET pose at the point's own time.
// Known answer (leeward's unit tests, src/measurement.rs): body-frame coordinates of the
// first point ~(-405.710, 1780.085, 4287.566) m (rel. 1e-3), range ~4660 m (rel. 1e-2; the
// range there is from the scanner, lever arm 0, i.e. the body-frame norm).
//
// What was compared: leeward's body frame is ours (x forward, y right, z down; NED attitude
// R = Rz(yaw) Ry(pitch) Rx(roll)) but it takes yaw = the SBET's *platform heading* and
// ignores the wander angle. Feeding our chain records whose heading is the platform heading
// reproduces its numbers (x differs by 0.11 m, inside the tolerance: we interpolate the
// pose at the point's time, leeward takes an SBET record). With the true heading (platform heading
// - wander, our reader's convention; see core/nav/sbet.h) the body-frame point is the same vector
// turned by the 1.02 deg wander angle about the vertical: same range and height, horizontal
// direction rotated; that is asserted too.
TEST(LasReaderTest, LeewardBodyFrameKnownAnswer) {
  const std::vector<NavRecord> records = ReadSbet(kLeeward + "sbet.out");
  std::vector<NavRecord> platform_heading_records = records;
  for (NavRecord& r : platform_heading_records) r.heading_rad = r.heading_rad + r.wander_rad;
  const Trajectory leeward_convention(platform_heading_records, "sbet.out (platform heading)");
  const Trajectory ours(records, "sbet.out");

  const std::vector<LasPoint> points = ReadLasPoints(kLeeward + "points.las");
  const LasPoint& p = points.front();
  ASSERT_TRUE(ours.Contains(p.gps_time));
  const Geodetic g = GeodeticFromUtm(11, p.position);

  const Eigen::Vector3d body_leeward = leeward_convention.LocalFromBodyAt(p.gps_time).Inverse() *
                                       leeward_convention.frame().LocalFromGeodetic(g);
  const Eigen::Vector3d expected(-405.710, 1780.085, 4287.566);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(body_leeward[a], expected[a], 1e-3 * std::abs(expected[a])) << "axis " << a;
  }
  EXPECT_NEAR(body_leeward.norm(), 4660.0, 1e-2 * 4660.0);

  // The same point from the ECEF file (PDAL's conversion) lands at the same body-frame
  // coordinates, to the file's 1 cm resolution.
  const LasPoint p_ecef = ReadLasPoints(kLeeward + "points_ecef.las").front();
  ASSERT_EQ(p_ecef.gps_time, p.gps_time);
  const Eigen::Vector3d body_from_ecef_file =
      leeward_convention.LocalFromBodyAt(p.gps_time).Inverse() *
      leeward_convention.frame().LocalFromEcef(p_ecef.position);
  EXPECT_LT((body_from_ecef_file - body_leeward).norm(), 0.02);

  const Eigen::Vector3d body_true =
      ours.LocalFromBodyAt(p.gps_time).Inverse() * ours.frame().LocalFromGeodetic(g);
  EXPECT_NEAR(body_true.norm(), body_leeward.norm(), 1e-6);
  const std::size_t k = ours.IntervalAt(p.gps_time);
  const double wander_deg = RadToDeg(records[k].wander_rad);
  // Turning the heading by -wander turns the point, seen from the body, by +wander about the
  // (nearly vertical, pitch 2.9 deg) down axis.
  const Eigen::Vector3d down_in_body =
      ours.LocalFromBodyAt(p.gps_time).rotation.transpose() * Eigen::Vector3d(0, 0, -1);
  const Eigen::Vector3d a = body_leeward - body_leeward.dot(down_in_body) * down_in_body;
  const Eigen::Vector3d b = body_true - body_true.dot(down_in_body) * down_in_body;
  const double turn_deg = RadToDeg(std::atan2(a.cross(b).dot(down_in_body), a.dot(b)));
  EXPECT_NEAR(turn_deg, wander_deg, 0.01);
  EXPECT_NEAR(body_true.dot(down_in_body), body_leeward.dot(down_in_body), 1e-3);
  std::printf("body frame, platform heading: (%.3f, %.3f, %.3f) m, range %.3f m\n",
              body_leeward.x(), body_leeward.y(), body_leeward.z(), body_leeward.norm());
  std::printf("body frame, true heading:     (%.3f, %.3f, %.3f) m, turned %.4f deg\n",
              body_true.x(), body_true.y(), body_true.z(), turn_deg);
}

template <typename T>
void Put(std::string* bytes, std::size_t offset, T value) {
  if (bytes->size() < offset + sizeof(T)) bytes->resize(offset + sizeof(T), '\0');
  std::memcpy(bytes->data() + offset, &value, sizeof(T));
}

// A hand-made LAS 1.4 file, point format 6, adjusted standard GPS time, 64-bit point count
// (legacy count 0), 2 extra bytes per record.
TEST(LasReaderTest, ReadsLas14PointFormat6) {
  std::string file(375, '\0');
  std::memcpy(file.data(), "LASF", 4);
  Put<std::uint16_t>(&file, 6, 1);  // global encoding: adjusted standard GPS time
  file[24] = 1;
  file[25] = 4;
  Put<std::uint16_t>(&file, 94, 375);
  Put<std::uint32_t>(&file, 96, 375);
  file[104] = 6;
  Put<std::uint16_t>(&file, 105, 32);
  for (int i = 0; i < 3; ++i) {
    Put<double>(&file, 131 + 8 * i, 0.001);
    Put<double>(&file, 155 + 8 * i, 1000.0 * (i + 1));
  }
  Put<std::uint64_t>(&file, 247, 2);
  for (int k = 0; k < 2; ++k) {
    std::string r(32, '\0');
    Put<std::int32_t>(&r, 0, 1234 + k);
    Put<std::int32_t>(&r, 4, -5678);
    Put<std::int32_t>(&r, 8, 42);
    Put<std::uint16_t>(&r, 12, 777);
    r[14] = static_cast<char>((3 << 4) | 2);  // return 2 of 3
    r[16] = 6;                                // building
    Put<std::int16_t>(&r, 18, -5000);         // -30 deg
    Put<std::uint16_t>(&r, 20, 9);
    Put<double>(&r, 22, 1.4e9 - 1e9 + 0.5 * k);
    file += r;
  }
  std::ofstream("format6.las", std::ios::binary).write(file.data(), static_cast<long>(file.size()));
  LasHeader header;
  const std::vector<LasPoint> points = ReadLasPoints("format6.las", &header);
  EXPECT_EQ(header.version_minor, 4);
  EXPECT_EQ(header.point_format, 6);
  EXPECT_EQ(header.point_count, 2u);
  EXPECT_TRUE(header.adjusted_standard_gps_time());
  ASSERT_EQ(points.size(), 2u);
  EXPECT_NEAR(points[1].position.x(), 1000.0 + 1.235, 1e-9);
  EXPECT_NEAR(points[1].position.y(), 2000.0 - 5.678, 1e-9);
  EXPECT_NEAR(points[1].position.z(), 3000.0 + 0.042, 1e-9);
  EXPECT_EQ(points[1].intensity, 777);
  EXPECT_EQ(points[1].return_number, 2);
  EXPECT_EQ(points[1].number_of_returns, 3);
  EXPECT_EQ(points[1].classification, 6);
  EXPECT_FLOAT_EQ(points[1].scan_angle_deg, -30.0f);
  EXPECT_EQ(points[1].point_source_id, 9);
  EXPECT_DOUBLE_EQ(points[1].gps_time, 4e8 + 0.5);
}

// Formats 7 - 10 extend format 6's 30 bytes (RGB, NIR, waveform packets): the same fields
// decode from the first 30. The CRS may sit in an extended VLR (a WKT, LAS 1.4).
TEST(LasReaderTest, ReadsFormats7To10AndAWktInAnExtendedVlr) {
  const std::string wkt = "GEOCCS[\"WGS 84\",AUTHORITY[\"EPSG\",\"4978\"]]";
  for (const auto& [format, length] :
       std::vector<std::pair<int, int>>{{7, 36}, {8, 38}, {9, 59}, {10, 67}}) {
    std::string file(375, '\0');
    std::memcpy(file.data(), "LASF", 4);
    Put<std::uint16_t>(&file, 6, 0x10);  // WKT
    file[24] = 1;
    file[25] = 4;
    Put<std::uint16_t>(&file, 94, 375);
    Put<std::uint32_t>(&file, 96, 375);
    file[104] = static_cast<char>(format);
    Put<std::uint16_t>(&file, 105, static_cast<std::uint16_t>(length));
    for (int i = 0; i < 3; ++i) Put<double>(&file, 131 + 8 * i, 0.01);
    Put<std::uint64_t>(&file, 247, 1);
    std::string r(static_cast<std::size_t>(length), '\x7f');  // RGB, NIR, waveform: noise
    Put<std::int32_t>(&r, 0, 100);
    Put<std::int32_t>(&r, 4, -200);
    Put<std::int32_t>(&r, 8, 300);
    Put<std::uint16_t>(&r, 12, 4321);
    r[14] = static_cast<char>((1 << 4) | 1);
    r[16] = 2;
    r[17] = 5;
    Put<std::int16_t>(&r, 18, 1000);  // 6 deg
    Put<std::uint16_t>(&r, 20, 12);
    Put<double>(&r, 22, 123.25);
    file += r;
    // One EVLR after the points: LASF_Projection / 2112.
    Put<std::uint64_t>(&file, 235, file.size());
    Put<std::uint32_t>(&file, 243, 1);
    std::string evlr(60, '\0');
    std::memcpy(evlr.data() + 2, "LASF_Projection", 15);
    Put<std::uint16_t>(&evlr, 18, 2112);
    Put<std::uint64_t>(&evlr, 20, wkt.size() + 1);
    file += evlr + wkt + std::string(1, '\0');
    const std::string name = "format" + std::to_string(format) + ".las";
    std::ofstream(name, std::ios::binary).write(file.data(), static_cast<long>(file.size()));
    LasHeader header;
    const std::vector<LasPoint> points = ReadLasPoints(name, &header);
    SCOPED_TRACE(name);
    EXPECT_EQ(header.point_format, format);
    EXPECT_EQ(header.crs_epsg, 4978);
    EXPECT_EQ(header.crs_source, "WKT VLR");
    ASSERT_EQ(points.size(), 1u);
    EXPECT_NEAR(points[0].position.x(), 1.0, 1e-12);
    EXPECT_NEAR(points[0].position.y(), -2.0, 1e-12);
    EXPECT_NEAR(points[0].position.z(), 3.0, 1e-12);
    EXPECT_EQ(points[0].intensity, 4321);
    EXPECT_EQ(points[0].classification, 2);
    EXPECT_EQ(points[0].user_data, 5);
    EXPECT_FLOAT_EQ(points[0].scan_angle_deg, 6.0f);
    EXPECT_EQ(points[0].point_source_id, 12);
    EXPECT_EQ(points[0].gps_time, 123.25);
  }
}

// Formats 0, 1 and 2 share their first bytes with format 3: the real file relabelled (its
// 34-byte records then carry extra bytes) decodes to the same positions, with GPS time only
// for format 1.
TEST(LasReaderTest, ReadsFormats0To2) {
  const std::vector<LasPoint> original = ReadLasPoints(kLeeward + "points.las");
  for (int format : {0, 1, 2}) {
    const std::string name = "format" + std::to_string(format) + ".las";
    LasHeader header;
    const std::vector<LasPoint> points =
        ReadLasPoints(PatchedCopy(name, 104, std::string(1, static_cast<char>(format))), &header);
    EXPECT_EQ(header.point_format, format);
    EXPECT_EQ(header.has_gps_time(), format == 1);
    ASSERT_EQ(points.size(), original.size());
    for (std::size_t i = 0; i < points.size(); i += 100) {
      EXPECT_EQ(points[i].position, original[i].position);
      EXPECT_EQ(points[i].intensity, original[i].intensity);
      EXPECT_EQ(points[i].scan_angle_deg, original[i].scan_angle_deg);
      EXPECT_EQ(points[i].gps_time, format == 1 ? original[i].gps_time : 0.0);
    }
  }
}

TEST(LasReaderTest, StreamsInBatches) {
  LasReader reader(kLeeward + "points.las");
  std::vector<LasPoint> batch;
  std::size_t total = 0, batches = 0;
  while (reader.ReadBatch(&batch, 500)) {
    total += batch.size();
    ++batches;
  }
  EXPECT_EQ(total, 1325u);
  EXPECT_EQ(batches, 3u);
  EXPECT_DOUBLE_EQ(reader.FractionRead(), 1.0);
}

TEST(LasReaderTest, BadFilesAreClearErrors) {
  EXPECT_THAT(ErrorOf("missing.las"), AllOf(HasSubstr("missing.las"), HasSubstr("cannot open")));
  EXPECT_THAT(ErrorOf(PatchedCopy("signature.las", 0, "LASX")),
              AllOf(HasSubstr("signature.las"), HasSubstr("at byte 0"), HasSubstr("LASF")));
  EXPECT_THAT(ErrorOf(PatchedCopy("version.las", 25, std::string(1, '\x05'))),
              AllOf(HasSubstr("at byte 24"), HasSubstr("version 1.5")));
  EXPECT_THAT(ErrorOf(PatchedCopy("laz.las", 104, std::string(1, '\x83'))),
              AllOf(HasSubstr("at byte 104"), HasSubstr("LAZ")));
  EXPECT_THAT(ErrorOf(PatchedCopy("format.las", 104, std::string(1, '\x0b'))),
              AllOf(HasSubstr("at byte 104"), HasSubstr("format 11")));
  // 653-byte header + VLRs, 34-byte records: cut in the middle of record 1000.
  EXPECT_THAT(ErrorOf(PatchedCopy("truncated.las", 0, "LASF", 653 + 34 * 1000 + 10)),
              AllOf(HasSubstr("truncated.las"), HasSubstr("at byte 34653"),
                    HasSubstr("announces 1325 points"), HasSubstr("holds 1000")));
  std::ofstream("short.las", std::ios::binary).write("LASF", 4);
  EXPECT_THAT(ErrorOf("short.las"), AllOf(HasSubstr("short.las"), HasSubstr("too short")));
}

}  // namespace
}  // namespace boresight

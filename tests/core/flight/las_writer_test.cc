// LasWriter: LAS 1.4 point format 6 files read back by our reader with identical coordinates,
// and checked field by field against the ASPRS LAS 1.4 (R15) specification by a decoder
// written here from its tables (header at fixed offsets, one WKT VLR, 30-byte records).
#include "core/flight/las_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/flight/las_reader.h"
#include "core/geometry/crs.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

template <typename T>
T At(const std::string& bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

std::vector<LasPoint> RandomUtmPoints(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> e(320000.0, 321500.0), nn(4181000.0, 4182000.0),
      h(2500.0, 2800.0), angle(-30.0, 30.0);
  std::vector<LasPoint> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    LasPoint& p = points[i];
    p.position = Eigen::Vector3d(e(rng), nn(rng), h(rng));
    p.gps_time = 400825.0 + 1e-5 * static_cast<double>(i);
    p.intensity = static_cast<std::uint16_t>(rng() & 0xFFFF);
    p.return_number = 1 + (i % 2);
    p.number_of_returns = 2;
    p.scan_angle_deg = static_cast<float>(angle(rng));
    p.point_source_id = static_cast<std::uint16_t>(i % 7);
    p.classification = 2;
  }
  return points;
}

TEST(LasWriterTest, ReadBackByOurReaderAndTheSpecification) {
  const std::vector<LasPoint> points = RandomUtmPoints(100003, 7);
  LasWriteOptions options;
  options.crs = Crs::FromEpsg(32611);
  options.file_source_id = 3;
  const std::string path = "written.las";
  fs::remove(path);
  {
    LasWriter writer(path, options);
    for (const LasPoint& p : points) writer.Write(p);
    EXPECT_FALSE(fs::exists(path));  // not under its name before it is complete
    writer.Commit();
  }
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(TemporaryPathFor(path)));

  // Our reader: the same header facts, coordinates within half a count (1 mm scale).
  LasHeader header;
  const std::vector<LasPoint> back = ReadLasPoints(path, &header);
  ASSERT_EQ(back.size(), points.size());
  EXPECT_EQ(header.version_minor, 4);
  EXPECT_EQ(header.point_format, 6);
  EXPECT_EQ(header.crs_epsg, 32611);
  EXPECT_EQ(header.crs_source, "WKT VLR");
  EXPECT_FALSE(header.adjusted_standard_gps_time());

  // The independent decoder (LAS 1.4 R15, tables 3, 5 and 7).
  const std::string bytes = ReadWholeFile(path);
  ASSERT_EQ(bytes.substr(0, 4), "LASF");
  EXPECT_EQ(At<std::uint16_t>(bytes, 4), 3);     // file source id
  EXPECT_EQ(At<std::uint16_t>(bytes, 6), 0x10);  // global encoding: WKT, GPS week time
  EXPECT_EQ(At<std::uint8_t>(bytes, 24), 1);     // version major
  EXPECT_EQ(At<std::uint8_t>(bytes, 25), 4);     // version minor
  EXPECT_EQ(At<std::uint16_t>(bytes, 94), 375);  // header size
  const auto point_offset = At<std::uint32_t>(bytes, 96);
  EXPECT_EQ(At<std::uint32_t>(bytes, 100), 1u);  // number of VLRs
  EXPECT_EQ(At<std::uint8_t>(bytes, 104), 6);    // point data record format
  EXPECT_EQ(At<std::uint16_t>(bytes, 105), 30);  // point data record length
  EXPECT_EQ(At<std::uint32_t>(bytes, 107), 0u);  // legacy count: 0 for formats 6-10
  EXPECT_EQ(At<std::uint64_t>(bytes, 247), points.size());
  EXPECT_EQ(At<std::uint64_t>(bytes, 255) + At<std::uint64_t>(bytes, 263), points.size());
  EXPECT_EQ(At<std::uint64_t>(bytes, 235), 0u);  // no EVLR
  EXPECT_EQ(bytes.size(), point_offset + 30 * points.size());
  // The VLR: LASF_Projection / 2112, the WKT null-terminated, ending at the point data.
  EXPECT_EQ(std::string(bytes.data() + 375 + 2), "LASF_Projection");
  EXPECT_EQ(At<std::uint16_t>(bytes, 375 + 18), 2112);
  const auto wkt_length = At<std::uint16_t>(bytes, 375 + 20);
  EXPECT_EQ(375u + 54u + wkt_length, point_offset);
  const std::string wkt(bytes.data() + 375 + 54);
  EXPECT_THAT(wkt, StartsWith("PROJCS[\"WGS 84 / UTM zone 11N\""));
  EXPECT_THAT(wkt, HasSubstr("PARAMETER[\"central_meridian\",-117]"));
  EXPECT_EQ(wkt.size() + 1, wkt_length);
  double scale[3], offset[3], lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    scale[a] = At<double>(bytes, 131 + 8 * a);
    offset[a] = At<double>(bytes, 155 + 8 * a);
    hi[a] = At<double>(bytes, 179 + 16 * a);
    lo[a] = At<double>(bytes, 187 + 16 * a);
    EXPECT_EQ(scale[a], 0.001);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const char* r = bytes.data() + point_offset + 30 * i;
    const std::string record(r, 30);
    for (int a = 0; a < 3; ++a) {
      const double x = At<std::int32_t>(record, 4 * a) * scale[a] + offset[a];
      ASSERT_EQ(x, back[i].position[a]) << "point " << i;  // identical to our reader's
      ASSERT_NEAR(x, points[i].position[a], 0.5 * scale[a] + 1e-9);
      ASSERT_GE(x, lo[a]);
      ASSERT_LE(x, hi[a]);
    }
    ASSERT_EQ(At<std::uint16_t>(record, 12), points[i].intensity);
    ASSERT_EQ(At<std::uint8_t>(record, 14) & 0x0F, points[i].return_number);
    ASSERT_EQ(At<std::uint8_t>(record, 14) >> 4, points[i].number_of_returns);
    ASSERT_EQ(At<std::uint8_t>(record, 16), 2);
    ASSERT_NEAR(At<std::int16_t>(record, 18) * 0.006, points[i].scan_angle_deg, 0.003 + 1e-6);
    ASSERT_EQ(At<std::uint16_t>(record, 20), points[i].point_source_id);
    ASSERT_EQ(At<double>(record, 22), points[i].gps_time);
    ASSERT_EQ(back[i].gps_time, points[i].gps_time);
  }
}

TEST(LasWriterTest, UncommittedFileLeavesNothing) {
  {
    LasWriteOptions options;
    options.crs = Crs::FromEpsg(4978);
    LasWriter writer("abandoned.las", options);
    for (const LasPoint& p : RandomUtmPoints(1000, 3)) writer.Write(p);
  }
  EXPECT_FALSE(fs::exists("abandoned.las"));
  EXPECT_FALSE(fs::exists(TemporaryPathFor("abandoned.las")));
}

TEST(LasWriterTest, EveryCrsRoundTripsThroughItsWkt) {
  for (int epsg : {32611, 32733, 4978, 4979, 4326}) {
    const Crs crs = Crs::FromEpsg(epsg);
    LasWriteOptions options;
    options.crs = crs;
    if (crs.kind() == Crs::Kind::kGeographic) options.scale = Eigen::Vector3d(1e-9, 1e-9, 1e-3);
    const Geodetic g{DegToRad(-12.5), DegToRad(16.3), 812.25};
    LasPoint p;
    p.position = crs.FromGeodetic(g);
    p.gps_time = 1.0;
    const std::string path = "crs" + std::to_string(epsg) + ".las";
    LasWriter writer(path, options);
    writer.Write(p);
    writer.Commit();
    LasHeader header;
    const std::vector<LasPoint> back = ReadLasPoints(path, &header);
    EXPECT_EQ(header.crs_epsg, epsg);
    const Eigen::Vector3d ecef = crs.EcefFrom(back[0].position);
    EXPECT_LT((ecef - EcefFromGeodetic(g)).norm(), 2e-3) << epsg;
  }
  EXPECT_THROW(Crs::FromEpsg(26911), Error);
  EXPECT_EQ(Crs::UtmFor(Geodetic{DegToRad(37.76), DegToRad(-119.02), 0}).epsg(), 32611);
}

}  // namespace
}  // namespace boresight

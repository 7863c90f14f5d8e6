// PCD files and the pcd-sweeps reader: our LZF against the real PJLab sweep (written by PCL),
// the three encodings read back identically, the drivers' time fields, and bad input.
#include "core/lidar/pcd.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/lidar/pcd_sweeps.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kPjlabSweep = std::string(BORESIGHT_REAL_DATA_DIR) +
                                "/pjlab-lidar2imu/top_center_lidar/2021-10-26-16-21-29-468.pcd";

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

LidarReaderOptions SweepOptions() {
  LidarReaderOptions o;
  o.format = "pcd-sweeps";
  o.min_range_m = 0.0;
  o.max_range_m = 1.0e6;
  return o;
}

LidarPoints ReadAll(const std::string& path, const LidarReaderOptions& options) {
  std::unique_ptr<LidarReader> reader = OpenLidarReader(path, options);
  LidarPoints all, batch;
  while (reader->ReadBatch(&batch)) all.insert(all.end(), batch.begin(), batch.end());
  EXPECT_DOUBLE_EQ(reader->FractionRead(), 1.0);
  return all;
}

TEST(PcdTest, RealBinaryCompressedSweepHasItsKnownHeaderAndValues) {
  const PcdCloud cloud = ReadPcd(kPjlabSweep);
  EXPECT_EQ(cloud.header.data, PcdData::kBinaryCompressed);
  EXPECT_EQ(cloud.header.points, 80787u);
  ASSERT_EQ(cloud.header.fields.size(), 6u);
  EXPECT_EQ(DescribeFields(cloud.header.fields),
            "x:float32 y:float32 z:float32 intensity:float32 ring:uint16 timestamp:float64");
  double t_min = 1e300, t_max = -1e300, ring_max = 0;
  for (std::size_t i = 0; i < cloud.header.points; ++i) {
    t_min = std::min(t_min, cloud.Value(i, 5));
    t_max = std::max(t_max, cloud.Value(i, 5));
    ring_max = std::max(ring_max, cloud.Value(i, 4));
  }
  EXPECT_NEAR(t_min, 1635236489.369082, 1e-6);  // SOURCE.txt
  EXPECT_NEAR(t_max, 1635236489.468977, 1e-6);
  EXPECT_EQ(ring_max, 60.0);
}

TEST(PcdTest, LzfRoundTripsAndMatchesTheRealSweepsCompression) {
  // Our compressor's output decompresses to the input, for random (incompressible), repetitive
  // and real data; the real file's own stream decompresses to what we recompress.
  std::mt19937 rng(7);
  std::vector<std::uint8_t> random(100000);
  for (auto& b : random) b = static_cast<std::uint8_t>(rng());
  std::vector<std::uint8_t> repetitive(100000);
  for (std::size_t i = 0; i < repetitive.size(); ++i)
    repetitive[i] = static_cast<std::uint8_t>(i % 7);
  const PcdCloud cloud = ReadPcd(kPjlabSweep);
  const std::vector<const std::vector<std::uint8_t>*> inputs = {&random, &repetitive, &cloud.bytes};
  for (const std::vector<std::uint8_t>* data : inputs) {
    const std::vector<std::uint8_t> compressed = LzfCompress(data->data(), data->size());
    std::vector<std::uint8_t> back(data->size());
    std::string problem;
    ASSERT_TRUE(
        LzfDecompress(compressed.data(), compressed.size(), back.data(), back.size(), &problem))
        << problem;
    EXPECT_EQ(back, *data);
    if (data == &repetitive) {
      EXPECT_LT(compressed.size(), data->size() / 50);
    }
  }
  // Corruption: a back reference before the output's start, a truncated stream.
  const std::uint8_t before_start[] = {0x20, 0x05};
  std::uint8_t out[16];
  std::string problem;
  EXPECT_FALSE(LzfDecompress(before_start, 2, out, 3, &problem));
  EXPECT_THAT(problem, HasSubstr("before the start"));
  const std::uint8_t literal_cut[] = {0x05, 'a', 'b'};
  EXPECT_FALSE(LzfDecompress(literal_cut, 3, out, 6, &problem));
  EXPECT_THAT(problem, HasSubstr("past the end"));
}

TEST(PcdTest, TheThreeEncodingsReadBackTheSamePoints) {
  fs::create_directories("encodings");
  LidarPoints points;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> coordinate(-50.0f, 50.0f);
  for (int i = 0; i < 2000; ++i) {
    LidarPoint p;
    p.time_gps_sow = 345600.0 + i * 1e-5;
    p.point_in_lidar_m = Eigen::Vector3f(coordinate(rng), coordinate(rng), coordinate(rng));
    p.intensity = static_cast<std::uint8_t>(i % 256);
    p.laser_id = static_cast<std::uint8_t>(i % 16);
    points.push_back(p);
  }
  for (PcdData data : {PcdData::kAscii, PcdData::kBinary, PcdData::kBinaryCompressed}) {
    for (TimeSystem system : {TimeSystem::kGpsSow, TimeSystem::kUnix}) {
      const std::string path = "encodings/" + ToString(data) + "_" + ToString(system) + ".pcd";
      WritePcdSweep(path, points, data, system, 18, 2400);
      LidarReaderOptions options = SweepOptions();
      options.time_system = ToString(system);
      const LidarPoints back = ReadAll(path, options);
      ASSERT_EQ(back.size(), points.size()) << path;
      for (std::size_t i = 0; i < points.size(); ++i) {
        ASSERT_EQ(back[i].point_in_lidar_m, points[i].point_in_lidar_m) << path << " point " << i;
        // GPS seconds of week are stored exactly; Unix seconds (1.77e9) to float64's 0.24 us.
        ASSERT_NEAR(back[i].time_gps_sow, points[i].time_gps_sow,
                    system == TimeSystem::kGpsSow ? 0.0 : 2.5e-7)
            << path;
        ASSERT_EQ(back[i].intensity, points[i].intensity);
        ASSERT_EQ(back[i].laser_id, points[i].laser_id);
      }
    }
  }
}

// A two-point cloud with the given time field, written as binary.
void WriteTimedCloud(const std::string& path, const std::string& field, ScalarType type, double t0,
                     double t1) {
  std::vector<PointField> fields = {{"x", ScalarType::kFloat32, 0, 1},
                                    {"y", ScalarType::kFloat32, 0, 1},
                                    {"z", ScalarType::kFloat32, 0, 1},
                                    {field, type, 0, 1}};
  const std::size_t step = 12 + ScalarSize(type);
  std::vector<std::uint8_t> records(2 * step);
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k)
      WriteScalar(5.0 + i + k, ScalarType::kFloat32, &records[i * step + 4 * k]);
    WriteScalar(i == 0 ? t1 : t0, type, &records[i * step + 12]);  // out of time order
  }
  WritePcd(path, fields, records, 2, PcdData::kBinary);
}

TEST(PcdTest, RelativeDriverTimeFieldsAddTheFileNamesStamp) {
  fs::create_directories("relative");
  const double stamp = 1750000000.25;  // Unix seconds, in the file name
  struct Case {
    std::string field;
    ScalarType type;
    double t0, t1, scale;
  };
  for (const Case& c : {Case{"t", ScalarType::kUint32, 1000, 51000000, 1e-9},         // Ouster
                        Case{"time", ScalarType::kFloat32, 0.001, 0.05, 1.0},         // Velodyne
                        Case{"offset_time", ScalarType::kUint32, 5000, 60000, 1e-9},  // Livox
                        Case{"time_offset_us", ScalarType::kFloat32, 10, 90000, 1e-6}}) {
    const std::string folder = "relative/" + c.field;
    fs::create_directories(folder);
    WriteTimedCloud(folder + "/1750000000.250000000.pcd", c.field, c.type, c.t0, c.t1);
    const LidarPoints points = ReadAll(folder, SweepOptions());
    ASSERT_EQ(points.size(), 2u) << c.field;
    const double sow0 = GpsSecondsOfWeek(stamp, TimeSystem::kUnix, 18);
    EXPECT_NEAR(points[0].time_gps_sow, sow0 + c.t0 * c.scale, 1e-6) << c.field;
    EXPECT_NEAR(points[1].time_gps_sow, sow0 + static_cast<float>(c.t1) * c.scale, 1e-6) << c.field;
    EXPECT_EQ(points[0].point_in_lidar_m.x(), 6.0f) << "sorted by time";
  }
  // Without a stamp in the name a relative field cannot be placed.
  fs::create_directories("relative/unnamed");
  WriteTimedCloud("relative/unnamed/sweep_a.pcd", "t", ScalarType::kUint32, 0, 10);
  EXPECT_THAT(ErrorOf([] { ReadAll("relative/unnamed", SweepOptions()); }),
              AllOf(HasSubstr("sweep_a.pcd"), HasSubstr("relative to the sweep's stamp"),
                    HasSubstr("file name must be the stamp")));
}

TEST(PcdTest, BadInputIsAClearError) {
  fs::create_directories("bad");
  // No time field at all: refused, naming the file and its fields.
  WriteTimedCloud("bad/no_time.pcd", "intensity", ScalarType::kFloat32, 1, 2);
  EXPECT_THAT(ErrorOf([] { ReadAll("bad/no_time.pcd", SweepOptions()); }),
              AllOf(HasSubstr("bad/no_time.pcd"), HasSubstr("no per-point time field"),
                    HasSubstr("intensity:float32"), HasSubstr("refused")));
  // Truncated binary_compressed and binary data; the real sweep cut in half.
  const std::string real = ReadWholeFile(kPjlabSweep);
  WriteFileAtomically("bad/cut.pcd", real.substr(0, real.size() / 2));
  EXPECT_THAT(ErrorOf([] { ReadPcd("bad/cut.pcd"); }),
              AllOf(HasSubstr("bad/cut.pcd"), HasSubstr("at byte"), HasSubstr("truncated")));
  std::string corrupt = real;
  for (std::size_t i = 2000; i < 2100; ++i) corrupt[i] = static_cast<char>(0xff);
  WriteFileAtomically("bad/corrupt.pcd", corrupt);
  EXPECT_THAT(ErrorOf([] { ReadPcd("bad/corrupt.pcd"); }),
              AllOf(HasSubstr("bad/corrupt.pcd"), HasSubstr("corrupt")));
  WriteTimedCloud("bad/binary.pcd", "timestamp", ScalarType::kFloat64, 1.7e9, 1.7e9 + 0.1);
  const std::string binary = ReadWholeFile("bad/binary.pcd");
  WriteFileAtomically("bad/binary_cut.pcd", binary.substr(0, binary.size() - 5));
  EXPECT_THAT(ErrorOf([] { ReadPcd("bad/binary_cut.pcd"); }),
              AllOf(HasSubstr("binary data is truncated"), HasSubstr("2 points need 40 bytes")));
  // Header problems.
  WriteFileAtomically("bad/header.pcd",
                      "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\n"
                      "DATA lzma\n");
  EXPECT_THAT(ErrorOf([] { ReadPcd("bad/header.pcd"); }), HasSubstr("DATA must be ascii"));
  WriteFileAtomically("bad/sizes.pcd", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n");
  EXPECT_THAT(ErrorOf([] { ReadPcd("bad/sizes.pcd"); }), HasSubstr("disagree in length"));
  WriteFileAtomically("bad/text.pcd",
                      "FIELDS x y z timestamp\nSIZE 4 4 4 8\nTYPE F F F F\n"
                      "WIDTH 2\nDATA ascii\n1 2 3 1.7e9\n1 2 x 1.7e9\n");
  EXPECT_THAT(ErrorOf([] { ReadPcd("bad/text.pcd"); }),
              AllOf(HasSubstr("'x' is not a number"), HasSubstr("point 1")));
  // An integer field's ascii value out of its range (found by the fuzzer: it was a cast with
  // undefined behaviour).
  WriteFileAtomically("bad/range.pcd",
                      "FIELDS x y z ring timestamp\nSIZE 4 4 4 2 8\n"
                      "TYPE F F F U F\nWIDTH 1\nDATA ascii\n1 2 3 -28.6 1.7e9\n");
  EXPECT_THAT(ErrorOf([] { ReadPcd("bad/range.pcd"); }),
              AllOf(HasSubstr("-28.6 does not fit field 'ring' (uint16"), HasSubstr("at byte")));
  std::uint8_t saturated[2];
  WriteScalar(-28.6, ScalarType::kUint16, saturated);
  EXPECT_EQ(ReadScalar(saturated, ScalarType::kUint16), 0.0);
  WriteScalar(1e9, ScalarType::kUint16, saturated);
  EXPECT_EQ(ReadScalar(saturated, ScalarType::kUint16), 65535.0);
  WriteFileAtomically("bad/not.pcd", "ply\nformat ascii 1.0\n");
  EXPECT_THAT(ErrorOf([] { ReadPcd("bad/not.pcd"); }), HasSubstr("not a PCD file"));
  // An empty folder.
  fs::create_directories("bad/empty");
  EXPECT_THAT(ErrorOf([] { OpenLidarReader("bad/empty", SweepOptions()); }),
              HasSubstr("holds no .pcd files"));
}

}  // namespace
}  // namespace boresight

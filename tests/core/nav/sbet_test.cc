#include "core/nav/sbet.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kLeewardSbet = std::string(BORESIGHT_REAL_DATA_DIR) + "/leeward-aerial/sbet.out";

void WriteRaw(const std::string& path, const std::vector<double>& doubles, std::size_t extra = 0) {
  std::string bytes(doubles.size() * 8 + extra, '\0');
  if (!doubles.empty()) std::memcpy(bytes.data(), doubles.data(), doubles.size() * 8);
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<long>(bytes.size()));
}

// Three well-formed raw records at 200 Hz.
std::vector<double> ThreeRawRecords() {
  std::vector<double> raw(3 * kSbetFieldsPerRecord, 0.0);
  for (int i = 0; i < 3; ++i) {
    raw[i * kSbetFieldsPerRecord + 0] = 1000.0 + 0.005 * i;
    raw[i * kSbetFieldsPerRecord + 1] = 0.6;
    raw[i * kSbetFieldsPerRecord + 2] = -2.0;
    raw[i * kSbetFieldsPerRecord + 3] = 100.0;
  }
  return raw;
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadSbet(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

bool BitEqual(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

void ExpectBitEqual(const NavRecord& a, const NavRecord& b, bool compare_wander) {
  EXPECT_TRUE(BitEqual(a.time_gps_sow, b.time_gps_sow));
  EXPECT_TRUE(BitEqual(a.position.latitude_rad, b.position.latitude_rad));
  EXPECT_TRUE(BitEqual(a.position.longitude_rad, b.position.longitude_rad));
  EXPECT_TRUE(BitEqual(a.position.height_m, b.position.height_m));
  for (int c = 0; c < 3; ++c) {
    EXPECT_TRUE(BitEqual(a.velocity_ned_mps[c], b.velocity_ned_mps[c])) << c;
    EXPECT_TRUE(BitEqual(a.acceleration_body_mps2[c], b.acceleration_body_mps2[c])) << c;
    EXPECT_TRUE(BitEqual(a.angular_rate_body_radps[c], b.angular_rate_body_radps[c])) << c;
  }
  EXPECT_TRUE(BitEqual(a.roll_rad, b.roll_rad));
  EXPECT_TRUE(BitEqual(a.pitch_rad, b.pitch_rad));
  EXPECT_TRUE(BitEqual(a.heading_rad, b.heading_rad));
  if (compare_wander) {
    EXPECT_TRUE(BitEqual(a.wander_rad, b.wander_rad));
  }
}

// Golden values: the leeward sample's SOURCE.txt (decoded upstream with Python's struct):
// 200 records at 200 Hz, t 400825.0013 .. 400825.9965 s, lat 37.7647 N, lon -119.0238,
// h ~6991.6 m, speed ~110 m/s, roll -0.09 deg, pitch 2.9 deg, (platform) heading 165 deg.
TEST(SbetTest, ReadsLeewardGoldenValues) {
  const std::vector<NavRecord> records = ReadSbet(kLeewardSbet);
  ASSERT_EQ(records.size(), 200u);
  const NavRecord& first = records.front();
  EXPECT_NEAR(first.time_gps_sow, 400825.0013, 1e-4);
  EXPECT_NEAR(records.back().time_gps_sow, 400825.9965, 1e-4);
  EXPECT_NEAR((records.back().time_gps_sow - first.time_gps_sow) / 199.0, 0.005, 1e-5);
  EXPECT_NEAR(RadToDeg(first.position.latitude_rad), 37.7647, 1e-4);
  EXPECT_NEAR(RadToDeg(first.position.longitude_rad), -119.0238, 1e-4);
  EXPECT_NEAR(first.position.height_m, 6991.6, 0.1);
  EXPECT_NEAR(first.velocity_ned_mps.head<2>().norm(), 110.0, 1.0);
  EXPECT_NEAR(RadToDeg(first.roll_rad), -0.09, 0.005);
  EXPECT_NEAR(RadToDeg(first.pitch_rad), 2.9, 0.01);
  // The file's platform heading is 165.0 deg; the true heading is 1.02 deg less.
  EXPECT_NEAR(RadToDeg(first.heading_rad + first.wander_rad), 165.0, 0.01);
  EXPECT_NEAR(RadToDeg(first.wander_rad), 1.0217, 1e-3);
  EXPECT_NEAR(RadToDeg(first.heading_rad), 163.987, 1e-3);
}

// The wander convention, checked on the real file: the horizontal velocity converted to NED
// must point where the positions move (finite differences), and "down" must match the
// height change. Treating (vx, vy) as (north, east) would be off by 2 x 21 deg in azimuth;
// ignoring the wander angle would leave a 1.02 deg offset.
TEST(SbetTest, WanderConventionMatchesLeewardPositions) {
  const std::vector<NavRecord> r = ReadSbet(kLeewardSbet);
  constexpr double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
  double max_azimuth_error_deg = 0.0, max_speed_error = 0.0, mean_down_error = 0.0;
  for (std::size_t i = 1; i + 1 < r.size(); ++i) {
    const double dt = r[i + 1].time_gps_sow - r[i - 1].time_gps_sow;
    const double lat = r[i].position.latitude_rad, h = r[i].position.height_m;
    const double w = std::sqrt(1.0 - e2 * std::sin(lat) * std::sin(lat));
    const double meridian = a * (1.0 - e2) / (w * w * w), normal = a / w;
    const double vn =
        (r[i + 1].position.latitude_rad - r[i - 1].position.latitude_rad) / dt * (meridian + h);
    const double ve = (r[i + 1].position.longitude_rad - r[i - 1].position.longitude_rad) / dt *
                      (normal + h) * std::cos(lat);
    const double vd = -(r[i + 1].position.height_m - r[i - 1].position.height_m) / dt;
    const Eigen::Vector3d& v = r[i].velocity_ned_mps;
    const double azimuth_error =
        RadToDeg(WrapAngleRad(std::atan2(ve, vn) - std::atan2(v.y(), v.x())));
    max_azimuth_error_deg = std::max(max_azimuth_error_deg, std::abs(azimuth_error));
    max_speed_error = std::max(max_speed_error, std::abs(std::hypot(vn, ve) - v.head<2>().norm()));
    mean_down_error += (vd - v.z()) / static_cast<double>(r.size() - 2);
  }
  EXPECT_LT(max_azimuth_error_deg, 0.02);
  EXPECT_LT(max_speed_error, 0.2);
  EXPECT_LT(std::abs(mean_down_error), 0.005);
  // Track (158.4 deg) and true heading (164.0 deg) differ by the crab angle into the wind.
  const NavRecord& mid = r[100];
  EXPECT_NEAR(RadToDeg(std::atan2(mid.velocity_ned_mps.y(), mid.velocity_ned_mps.x())), 158.37,
              0.02);
}

TEST(SbetTest, WriteReadRoundTripIsBitExact) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<NavRecord> records(1000);
  for (std::size_t i = 0; i < records.size(); ++i) {
    NavRecord& r = records[i];
    r.time_gps_sow = 345600.0 + 0.001 * static_cast<double>(i) + 1e-7 * u(rng);
    r.position = Geodetic{0.7 + 1e-4 * u(rng), -0.2 + 1e-4 * u(rng), 120.0 + u(rng)};
    r.velocity_ned_mps = 10.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    r.roll_rad = 0.2 * u(rng);
    r.pitch_rad = 0.2 * u(rng);
    r.heading_rad = 3.1 * u(rng);
    r.acceleration_body_mps2 = Eigen::Vector3d(u(rng), u(rng), 9.8 + u(rng));
    r.angular_rate_body_radps = 0.1 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  }
  WriteSbet("roundtrip.out", records);
  const std::vector<NavRecord> back = ReadSbet("roundtrip.out");
  ASSERT_EQ(back.size(), records.size());
  for (std::size_t i = 0; i < records.size(); ++i) ExpectBitEqual(records[i], back[i], true);
}

// A real file (wander != 0) read, written (wander 0) and read again keeps every decoded
// value bit for bit; writing that again gives the same bytes.
TEST(SbetTest, RealFileRewrittenWithZeroWanderKeepsValues) {
  const std::vector<NavRecord> original = ReadSbet(kLeewardSbet);
  WriteSbet("leeward_rewritten.out", original);
  const std::vector<NavRecord> back = ReadSbet("leeward_rewritten.out");
  ASSERT_EQ(back.size(), original.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    ExpectBitEqual(original[i], back[i], false);
    EXPECT_EQ(back[i].wander_rad, 0.0);
  }
  WriteSbet("leeward_rewritten_twice.out", back);
  EXPECT_EQ(Sha256OfFile("leeward_rewritten.out"), Sha256OfFile("leeward_rewritten_twice.out"));
}

TEST(SbetTest, StreamingReaderReportsProgress) {
  SbetReader reader(kLeewardSbet);
  EXPECT_EQ(reader.record_count(), 200u);
  NavRecord record;
  int n = 0;
  while (reader.Next(&record)) {
    ++n;
    if (n == 50) {
      EXPECT_DOUBLE_EQ(reader.FractionRead(), 0.25);
    }
  }
  EXPECT_EQ(n, 200);
  EXPECT_FALSE(reader.Next(&record));
}

TEST(SbetTest, EmptyFileIsAnError) {
  WriteRaw("empty.out", {});
  EXPECT_THAT(ErrorOf("empty.out"),
              AllOf(HasSubstr("empty.out"), HasSubstr("at byte 0"), HasSubstr("empty")));
}

TEST(SbetTest, MissingFileIsAnError) {
  EXPECT_THAT(ErrorOf("no_such_file.out"),
              AllOf(HasSubstr("no_such_file.out"), HasSubstr("cannot open")));
}

TEST(SbetTest, PartialLastRecordIsAnError) {
  WriteRaw("partial.out", ThreeRawRecords(), 40);
  EXPECT_THAT(ErrorOf("partial.out"), AllOf(HasSubstr("partial.out"), HasSubstr("at byte 408"),
                                            HasSubstr("partial last SBET record: 40 of 136")));
}

TEST(SbetTest, RepeatedTimeIsAnError) {
  std::vector<double> raw = ThreeRawRecords();
  raw[2 * kSbetFieldsPerRecord] = raw[kSbetFieldsPerRecord];
  WriteRaw("repeated.out", raw);
  EXPECT_THAT(ErrorOf("repeated.out"), AllOf(HasSubstr("repeated.out"), HasSubstr("at byte 272"),
                                             HasSubstr("record 2"), HasSubstr("repeats")));
}

TEST(SbetTest, DecreasingTimeIsAnError) {
  std::vector<double> raw = ThreeRawRecords();
  raw[kSbetFieldsPerRecord] = 999.0;
  WriteRaw("decreasing.out", raw);
  EXPECT_THAT(ErrorOf("decreasing.out"),
              AllOf(HasSubstr("at byte 136"), HasSubstr("is earlier than")));
}

TEST(SbetTest, WeekRolloverIsNamed) {
  std::vector<double> raw = ThreeRawRecords();
  raw[0] = 604799.990;
  raw[kSbetFieldsPerRecord] = 604799.995;
  raw[2 * kSbetFieldsPerRecord] = 0.0;
  WriteRaw("rollover.out", raw);
  EXPECT_THAT(ErrorOf("rollover.out"),
              AllOf(HasSubstr("at byte 272"), HasSubstr("GPS week rollover")));
}

TEST(SbetTest, NanIsAnErrorNamingTheField) {
  std::vector<double> raw = ThreeRawRecords();
  raw[2 * kSbetFieldsPerRecord + 8] = std::numeric_limits<double>::quiet_NaN();  // pitch
  WriteRaw("nan.out", raw);
  EXPECT_THAT(ErrorOf("nan.out"), AllOf(HasSubstr("nan.out"), HasSubstr("at byte 336"),
                                        HasSubstr("pitch is not a finite number")));
}

TEST(SbetTest, DegreesInsteadOfRadiansAreCaught) {
  std::vector<double> raw = ThreeRawRecords();
  raw[1] = 37.76;  // latitude in degrees
  WriteRaw("degrees.out", raw);
  EXPECT_THAT(ErrorOf("degrees.out"), AllOf(HasSubstr("at byte 8"), HasSubstr("latitude")));
}

TEST(SbetTest, WriterRejectsNonIncreasingTimes) {
  std::vector<NavRecord> records(2);
  records[0].time_gps_sow = records[1].time_gps_sow = 5.0;
  try {
    WriteSbet("bad_write.out", records);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("bad_write.out"), HasSubstr("record 1")));
  }
}

// Speed figure: records decoded per second (file in the page cache after writing it).
TEST(SbetTest, ReadThroughput) {
  std::vector<NavRecord> records(200000);
  for (std::size_t i = 0; i < records.size(); ++i) {
    records[i].time_gps_sow = 0.001 * static_cast<double>(i);
    records[i].position = Geodetic{0.7, 0.1, 50.0};
  }
  WriteSbet("throughput.out", records);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<NavRecord> back = ReadSbet("throughput.out");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(back.size(), records.size());
  const double rate = static_cast<double>(back.size()) / seconds;
  std::printf("SBET read: %.1f million records/s (%.0f MB/s)\n", rate * 1e-6,
              rate * kSbetRecordBytes * 1e-6);
  RecordProperty("sbet_records_per_second", std::to_string(rate));
  EXPECT_GT(rate, 1e5);
  std::remove("throughput.out");
}

}  // namespace
}  // namespace boresight

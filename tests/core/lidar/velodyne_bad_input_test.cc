// Bad input must become boresight::Error naming the file, the byte offset and the problem.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "core/lidar/lidar_reader.h"
#include "core/lidar/nmea.h"
#include "core/lidar/velodyne_decoder.h"
#include "core/lidar/velodyne_writer.h"
#include "core/util/error.h"
#include "synthetic_capture.h"

namespace boresight {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::vector<std::uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

void WriteBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

// Reads the whole file; returns the Error message ("" if none was thrown).
std::string ReadError(const std::string& path, LidarReaderOptions options = {}) {
  try {
    auto reader = OpenLidarReader(path, options);
    LidarPoints batch;
    while (reader->ReadBatch(&batch)) {
    }
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string GoodCapture(const std::string& path, int packets = 20) {
  testing_support::SyntheticCaptureOptions o;
  o.packets = packets;
  testing_support::WriteSyntheticCapture(path, o);
  return path;
}

TEST(VelodyneBadInput, MissingFile) {
  EXPECT_THAT(ReadError("no_such_file.pcap"),
              AllOf(HasSubstr("no_such_file.pcap"), HasSubstr("cannot open")));
}

TEST(VelodyneBadInput, EmptyAndGarbageFiles) {
  WriteBytes("empty.pcap", {});
  EXPECT_THAT(ReadError("empty.pcap"),
              AllOf(HasSubstr("empty.pcap: at byte 0"), HasSubstr("too short")));
  std::mt19937 rng(5);
  std::vector<std::uint8_t> garbage(5000);
  for (auto& b : garbage) b = static_cast<std::uint8_t>(rng());
  WriteBytes("garbage.pcap", garbage);
  EXPECT_THAT(ReadError("garbage.pcap"),
              AllOf(HasSubstr("garbage.pcap: at byte 0"), HasSubstr("not a pcap file")));
  std::vector<std::uint8_t> pcapng = {0x0A, 0x0D, 0x0D, 0x0A};
  pcapng.resize(64, 0);
  WriteBytes("capture.pcapng", pcapng);
  EXPECT_THAT(ReadError("capture.pcapng"), HasSubstr("pcapng"));
}

TEST(VelodyneBadInput, TruncatedCapture) {
  const std::vector<std::uint8_t> good = ReadBytes(GoodCapture("good.pcap"));
  // Cut in the middle of the third data record, and in the middle of a record header.
  const std::size_t record = 16 + 42 + 1206;
  std::vector<std::uint8_t> cut(good.begin(), good.begin() + 24 + 2 * record + 700);
  WriteBytes("truncated.pcap", cut);
  EXPECT_THAT(ReadError("truncated.pcap"),
              AllOf(HasSubstr("truncated.pcap: at byte " + std::to_string(24 + 2 * record)),
                    HasSubstr("truncated pcap record")));
  cut.resize(24 + 2 * record + 9);
  WriteBytes("truncated_header.pcap", cut);
  EXPECT_THAT(ReadError("truncated_header.pcap"), HasSubstr("truncated pcap record header"));
}

TEST(VelodyneBadInput, CorruptRecordLength) {
  std::vector<std::uint8_t> bytes = ReadBytes(GoodCapture("good_len.pcap"));
  const std::size_t record = 16 + 42 + 1206;
  WriteU32Le(0x7FFFFFFF, bytes.data() + 24 + record + 8);  // captured length of record 2
  WriteBytes("bad_length.pcap", bytes);
  EXPECT_THAT(ReadError("bad_length.pcap"),
              AllOf(HasSubstr("at byte " + std::to_string(24 + record)),
                    HasSubstr("corrupt pcap record header")));
}

TEST(VelodyneBadInput, WrongLinkType) {
  std::vector<std::uint8_t> bytes = ReadBytes(GoodCapture("good_link.pcap"));
  WriteU32Le(105, bytes.data() + 20);  // IEEE 802.11
  WriteBytes("wifi.pcap", bytes);
  EXPECT_THAT(ReadError("wifi.pcap"),
              AllOf(HasSubstr("wifi.pcap: at byte 20"), HasSubstr("link type 105")));
}

TEST(VelodyneBadInput, NonVelodyneTrafficIsSkippedAndCounted) {
  const std::string path = "mixed.pcap";
  {
    VelodynePcapWriter writer(path);
    const std::uint8_t dns[40] = {};
    writer.WriteUdpPacket(1773572400000000LL, 5353, dns, sizeof(dns));
    Vlp16DataPacket packet;
    packet.timestamp_us_past_hour = 5000;
    packet.blocks[0].returns[0].distance_m = 5.0;
    writer.WriteDataPacket(1773572400001000LL, EncodeVlp16DataPacket(packet));
    const std::uint8_t short_on_data_port[100] = {};
    writer.WriteUdpPacket(1773572400002000LL, 2368, short_on_data_port, 100);
    const std::uint8_t short_position[300] = {};
    writer.WriteUdpPacket(1773572400003000LL, 8308, short_position, 300);
    writer.Close();
  }
  LidarReaderOptions options;
  auto reader = OpenLidarReader(path, options);
  LidarPoints batch, all;
  while (reader->ReadBatch(&batch)) all.insert(all.end(), batch.begin(), batch.end());
  EXPECT_EQ(all.size(), 1u);
  EXPECT_EQ(reader->stats().data_packets, 1u);
  EXPECT_EQ(reader->stats().position_packets, 0u);
  EXPECT_EQ(reader->stats().other_packets, 3u);
}

std::string CaptureWithPatchedPacket(const std::string& path, int packet_index, std::size_t byte,
                                     std::uint8_t value) {
  VelodynePcapWriter writer(path);
  for (int i = 0; i < 3; ++i) {
    Vlp16DataPacket packet;
    packet.timestamp_us_past_hour = 1000 + 1327 * i;
    for (int b = 0; b < 12; ++b) {
      packet.blocks[b].azimuth_centideg = static_cast<std::uint16_t>(40 * (12 * i + b));
    }
    VelodyneDataPayload payload = EncodeVlp16DataPacket(packet);
    if (i == packet_index) payload[byte] = value;
    writer.WriteDataPacket(1773572400000000LL + 1327 * i, payload);
  }
  writer.Close();
  return path;
}

TEST(VelodyneBadInput, UnknownProductId) {
  const std::string path = CaptureWithPatchedPacket("product.pcap", 0, 1205, 0x99);
  EXPECT_THAT(ReadError(path),
              AllOf(HasSubstr("product.pcap: at byte " + std::to_string(24 + 16 + 42 + 1205)),
                    HasSubstr("unknown Velodyne product id 0x99")));
}

TEST(VelodyneBadInput, ProductIdChangingMidFile) {
  const std::string path = CaptureWithPatchedPacket("product_change.pcap", 2, 1205, 0x28);
  const std::size_t record = 16 + 42 + 1206;
  EXPECT_THAT(ReadError(path),
              AllOf(HasSubstr("at byte " + std::to_string(24 + 2 * record + 16 + 42 + 1205)),
                    HasSubstr("product id 0x28 differs")));
}

TEST(VelodyneBadInput, BadBlockFlag) {
  const std::string path = CaptureWithPatchedPacket("flag.pcap", 1, 300, 0x12);
  const std::size_t record = 16 + 42 + 1206;
  EXPECT_THAT(ReadError(path),
              AllOf(HasSubstr("flag.pcap: at byte " + std::to_string(24 + record + 16 + 42 + 300)),
                    HasSubstr("data block 3 has flag")));
}

TEST(VelodyneBadInput, AzimuthOutOfRange) {
  const std::string path = CaptureWithPatchedPacket("azimuth.pcap", 1, 103, 0xFF);
  EXPECT_THAT(ReadError(path), HasSubstr("azimuth 65"));
}

TEST(VelodyneBadInput, BadOptions) {
  LidarReaderOptions options;
  options.format = "ouster-pcap";
  EXPECT_THAT(ReadError("any.pcap", options), HasSubstr("ouster-pcap"));
  options = LidarReaderOptions();
  options.model = "HDL-64E";
  EXPECT_THAT(ReadError("any.pcap", options), HasSubstr("HDL-64E"));
  options = LidarReaderOptions();
  options.max_range_m = 0.1;
  EXPECT_THROW(options.Check(), Error);
  options = LidarReaderOptions();
  options.leap_seconds = -1;
  EXPECT_THROW(options.Check(), Error);
  EXPECT_NO_THROW(LidarReaderOptions().Check());
  options = LidarReaderOptions();
  options.model = "auto";
  EXPECT_NO_THROW(options.Check());
}

TEST(VelodyneBadInput, CalibrationXml) {
  WriteBytes("not_xml.xml", {'h', 'e', 'l', 'l', 'o'});
  EXPECT_THAT(
      [] {
        try {
          VelodyneCalibration::FromXmlFile("not_xml.xml");
        } catch (const Error& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      AllOf(HasSubstr("not_xml.xml"), HasSubstr("no <DB>")));
  const std::string bad =
      "<boost_serialization><DB><distLSB_>0.2</distLSB_><points_><item><px><id_>0</id_>"
      "<vertCorrection_>abc</vertCorrection_></px></item></points_></DB></boost_serialization>";
  WriteBytes("bad_number.xml", std::vector<std::uint8_t>(bad.begin(), bad.end()));
  try {
    VelodyneCalibration::FromXmlFile("bad_number.xml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(),
                AllOf(HasSubstr("bad_number.xml: at byte " + std::to_string(bad.find("abc"))),
                      HasSubstr("vertCorrection_")));
  }
  // A calibration with too few lasers for the sensor.
  const std::string few =
      "<boost_serialization><DB><points_><item><px><id_>0</id_><vertCorrection_>-15"
      "</vertCorrection_></px></item></points_></DB></boost_serialization>";
  WriteBytes("few.xml", std::vector<std::uint8_t>(few.begin(), few.end()));
  LidarReaderOptions options;
  options.calibration_xml = "few.xml";
  EXPECT_THAT(ReadError(GoodCapture("good_xml.pcap"), options),
              AllOf(HasSubstr("few.xml"), HasSubstr("needs 16")));
}

TEST(Nmea, ParsesAndRejects) {
  GprmcFix fix;
  std::string problem;
  ASSERT_TRUE(ParseGprmc(
      "$GPRMC,081802.00,A,3649.7478558,N,00224.4542928,W,0.034,212.5,210116,0.0,E,A*2E\r\n", &fix,
      &problem))
      << problem;
  EXPECT_EQ(fix.day, 21);
  EXPECT_EQ(fix.month, 1);
  EXPECT_EQ(fix.year, 2016);
  EXPECT_NEAR(fix.latitude_deg, 36 + 49.7478558 / 60, 1e-9);
  EXPECT_NEAR(fix.longitude_deg, -(2 + 24.4542928 / 60), 1e-9);
  // 2016-01-21 08:18:02 UTC (checked with `date -u -d @1453364282`).
  EXPECT_DOUBLE_EQ(fix.UnixSeconds(), 1453364282.0);
  EXPECT_FALSE(
      ParseGprmc("$GPRMC,081802.00,A,3649.7478558,N,00224.4542928,W,0.034,212.5,210116,0.0,E,A*2F",
                 &fix, &problem));
  EXPECT_THAT(problem, HasSubstr("checksum"));
  EXPECT_FALSE(ParseGprmc("$GPGGA,1,2,3", &fix, &problem));
  EXPECT_FALSE(ParseGprmc("$GPRMC,99xx02,A,,,,,,,210116,,", &fix, &problem));
  EXPECT_FALSE(ParseGprmc("$GPRMC,081802,A,,,,,,,211316,,", &fix, &problem));
  EXPECT_THAT(problem, HasSubstr("date"));
}

TEST(Nmea, GpsTimeConversion) {
  // GPS epoch 1980-01-06 is second 0 of week 0; 2016-01-21 (Thursday) 08:18:02 UTC + 17 s.
  EXPECT_DOUBLE_EQ(GpsSecondsOfWeekFromUnix(315964800.0, 0), 0.0);
  EXPECT_DOUBLE_EQ(GpsSecondsOfWeekFromUnix(1453364282.0, 17),
                   4 * 86400.0 + 8 * 3600.0 + 18 * 60.0 + 2.0 + 17.0);
  // Saturday 23:59:50 UTC + 18 s is already the next GPS week.
  const double saturday_night = DaysFromCivil(2026, 3, 14) * 86400.0 + 86390.0;
  EXPECT_DOUBLE_EQ(GpsSecondsOfWeekFromUnix(saturday_night, 18), 8.0);
  // Hour resolution near the boundary.
  const double t = 1773572400.0;  // 11:00:00
  EXPECT_DOUBLE_EQ(ResolveMicrosecondsPastHour(3599.5e6, t + 0.2), t - 0.5);
  EXPECT_DOUBLE_EQ(ResolveMicrosecondsPastHour(0.3e6, t - 0.2), t + 0.3);
}

}  // namespace
}  // namespace boresight

namespace boresight {
namespace {

// Seeded random corruption of a valid capture (byte flips, truncation, inserted bytes): every
// outcome is either a clean read or an Error naming the file; never a crash or a hang.
TEST(VelodyneBadInput, RandomCorruptionNeverCrashes) {
  const std::vector<std::uint8_t> good = ReadBytes(GoodCapture("fuzz_source.pcap", 60));
  std::mt19937 rng(20261212);
  int errors = 0, clean = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::uint8_t> bytes = good;
    const int kind = trial % 3;
    if (kind == 0) {
      const int flips = 1 + static_cast<int>(rng() % 20);
      for (int i = 0; i < flips; ++i)
        bytes[rng() % bytes.size()] = static_cast<std::uint8_t>(rng());
    } else if (kind == 1) {
      bytes.resize(rng() % bytes.size());
    } else {
      const std::size_t at = rng() % bytes.size();
      bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at), 1 + rng() % 7,
                   static_cast<std::uint8_t>(rng()));
    }
    WriteBytes("fuzz.pcap", bytes);
    const std::string error = ReadError("fuzz.pcap");
    if (error.empty()) {
      ++clean;
    } else {
      ++errors;
      EXPECT_THAT(error, HasSubstr("fuzz.pcap")) << "trial " << trial;
    }
  }
  EXPECT_GT(errors, 100);
  EXPECT_GT(clean, 10);  // flips inside ranges and reflectivities are still valid captures
}

}  // namespace
}  // namespace boresight

#include "core/lidar/velodyne_writer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "core/lidar/nmea.h"
#include "core/util/error.h"

namespace boresight {
namespace {

std::vector<std::uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

Vlp16DataPacket RandomPacket(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> range(0.0, 130.0);
  Vlp16DataPacket packet;
  packet.timestamp_us_past_hour = 123456789;
  for (int b = 0; b < 12; ++b) {
    packet.blocks[b].azimuth_centideg = static_cast<std::uint16_t>((35900 + 40 * b) % 36000);
    for (int c = 0; c < 32; ++c) {
      packet.blocks[b].returns[c].distance_m = (c % 7 == 0) ? 0.0 : range(rng);
      packet.blocks[b].returns[c].reflectivity = static_cast<std::uint8_t>(rng() & 0xFF);
    }
  }
  return packet;
}

TEST(VelodyneWriter, DataPacketLayout) {
  const Vlp16DataPacket packet = RandomPacket(7);
  const VelodyneDataPayload bytes = EncodeVlp16DataPacket(packet);
  for (int b = 0; b < 12; ++b) {
    const std::uint8_t* p = bytes.data() + 100 * b;
    EXPECT_EQ(p[0], 0xFF);
    EXPECT_EQ(p[1], 0xEE);
    EXPECT_EQ(ReadU16Le(p + 2), packet.blocks[b].azimuth_centideg);
    for (int c = 0; c < 32; ++c) {
      EXPECT_NEAR(ReadU16Le(p + 4 + 3 * c) * 0.002, packet.blocks[b].returns[c].distance_m, 0.001);
      EXPECT_EQ(p[4 + 3 * c + 2], packet.blocks[b].returns[c].reflectivity);
    }
  }
  EXPECT_EQ(ReadU32Le(bytes.data() + 1200), 123456789u);
  EXPECT_EQ(bytes[1204], 0x37);
  EXPECT_EQ(bytes[1205], 0x22);
}

TEST(VelodyneWriter, RejectsOutOfRangeInput) {
  Vlp16DataPacket packet;
  packet.blocks[3].azimuth_centideg = 36000;
  EXPECT_THROW(EncodeVlp16DataPacket(packet), Error);
  packet.blocks[3].azimuth_centideg = 0;
  packet.blocks[0].returns[5].distance_m = 131.1;
  EXPECT_THROW(EncodeVlp16DataPacket(packet), Error);
  packet.blocks[0].returns[5].distance_m = -0.1;
  EXPECT_THROW(EncodeVlp16DataPacket(packet), Error);
  packet.blocks[0].returns[5].distance_m = 1.0;
  packet.timestamp_us_past_hour = 3600u * 1000000u;
  EXPECT_THROW(EncodeVlp16DataPacket(packet), Error);
  EXPECT_THROW(EncodePositionPacket(0, std::string(307, 'x')), Error);
}

TEST(VelodyneWriter, PositionPacketCarriesValidGprmc) {
  GprmcFix fix;
  fix.year = 2016;
  fix.month = 1;
  fix.day = 21;
  fix.hour = 8;
  fix.minute = 18;
  fix.second = 2.0;
  fix.latitude_deg = 36.0 + 49.7478558 / 60.0;
  fix.longitude_deg = -(2.0 + 24.4542928 / 60.0);
  fix.speed_knots = 0.034;
  fix.course_deg = 212.5;
  const std::string sentence = FormatGprmc(fix);
  const VelodynePositionPayload bytes = EncodePositionPacket(1082342001u, sentence);
  EXPECT_EQ(ReadU32Le(bytes.data() + 198), 1082342001u);
  EXPECT_EQ(bytes[202], 2);  // PPS locked
  const std::string text(reinterpret_cast<const char*>(bytes.data() + 206));
  EXPECT_EQ(text, sentence);
  GprmcFix parsed;
  std::string problem;
  ASSERT_TRUE(ParseGprmc(text, &parsed, &problem)) << problem;
  EXPECT_EQ(parsed.year, 2016);
  EXPECT_EQ(parsed.hour, 8);
  EXPECT_NEAR(parsed.latitude_deg, fix.latitude_deg, 1e-7);
  EXPECT_NEAR(parsed.longitude_deg, fix.longitude_deg, 1e-7);
}

TEST(VelodyneWriter, PcapIsByteIdenticalAndWellFormed) {
  const std::string a = "writer_a.pcap";
  const std::string b = "writer_b.pcap";
  for (const std::string& path : {a, b}) {
    VelodynePcapWriter writer(path);
    for (int i = 0; i < 5; ++i) {
      writer.WriteDataPacket(1453364282000000LL + 1327 * i,
                             EncodeVlp16DataPacket(RandomPacket(100 + i)));
    }
    writer.WritePositionPacket(1453364282010000LL, EncodePositionPacket(1082342001u, "$GPRMC"));
    writer.Close();
  }
  const std::vector<std::uint8_t> bytes_a = ReadBytes(a);
  EXPECT_EQ(bytes_a, ReadBytes(b));
  ASSERT_EQ(bytes_a.size(), 24u + 5 * (16 + 42 + 1206) + (16 + 42 + 512));
  EXPECT_EQ(ReadU32Le(bytes_a.data()), 0xA1B2C3D4u);
  EXPECT_EQ(ReadU32Le(bytes_a.data() + 20), 1u);  // Ethernet
  const std::uint8_t* ip = bytes_a.data() + 24 + 16 + 14;
  EXPECT_EQ(ip[0], 0x45);
  EXPECT_EQ((ip[2] << 8 | ip[3]), 20 + 8 + 1206);
  EXPECT_EQ((ip[10] << 8 | ip[11]), Ipv4HeaderChecksum(ip, 20));
  // Summing all header words including the checksum gives 0xFFFF.
  std::uint32_t sum = 0;
  for (int i = 0; i < 20; i += 2) sum += static_cast<std::uint32_t>(ip[i] << 8 | ip[i + 1]);
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  EXPECT_EQ(sum, 0xFFFFu);
  EXPECT_EQ(ip[12], 192);
  EXPECT_EQ(ip[15], 201);
  EXPECT_EQ(ip[16], 255);
  const std::uint8_t* udp = ip + 20;
  EXPECT_EQ((udp[2] << 8 | udp[3]), 2368);
  EXPECT_EQ((udp[4] << 8 | udp[5]), 8 + 1206);
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(VelodyneWriter, UnclosedWriterLeavesNoFile) {
  {
    VelodynePcapWriter writer("unclosed.pcap");
    writer.WriteDataPacket(0, EncodeVlp16DataPacket(Vlp16DataPacket()));
  }
  EXPECT_FALSE(std::ifstream("unclosed.pcap").good());
  EXPECT_FALSE(std::ifstream("unclosed.pcap.partial").good());
}

TEST(VelodyneTiming, Vlp16TableMatchesManual) {
  EXPECT_DOUBLE_EQ(Vlp16FiringTimeOffsetUs(0, 0, 0), 0.0);
  EXPECT_DOUBLE_EQ(Vlp16FiringTimeOffsetUs(0, 0, 15), 15 * 2.304);
  EXPECT_DOUBLE_EQ(Vlp16FiringTimeOffsetUs(0, 1, 0), 55.296);
  EXPECT_NEAR(Vlp16FiringTimeOffsetUs(11, 1, 15), 11 * 110.592 + 55.296 + 15 * 2.304, 1e-9);
  EXPECT_DOUBLE_EQ(Vlp16FiringTimeOffsetUs(3, 0, 2, /*dual_return=*/true),
                   Vlp16FiringTimeOffsetUs(2, 0, 2, /*dual_return=*/true));
  EXPECT_NEAR(PacketPeriodUs(VelodyneModel::kVlp16, false), 1327.104, 1e-9);
  EXPECT_NEAR(PacketPeriodUs(VelodyneModel::kHdl32e, false), 552.96, 1e-9);
  EXPECT_DOUBLE_EQ(FiringTimeOffsetUs(VelodyneModel::kVlp32c, false, 1, 3), 55.296 + 2.304);
}

}  // namespace
}  // namespace boresight

// Encode -> pcap -> OpenLidarReader round trips on synthetic captures with known truth,
// including the hour roll-over, a skewed capture clock and a capture without NMEA.

#include <gtest/gtest.h>
#include <pcap/pcap.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "core/lidar/lidar_reader.h"
#include "core/lidar/velodyne_decoder.h"
#include "synthetic_capture.h"

namespace boresight {
namespace {

using testing_support::SyntheticCaptureOptions;
using testing_support::TruePoint;
using testing_support::WriteSyntheticCapture;

LidarPoints ReadAll(const std::string& path, const LidarReaderOptions& options,
                    LidarReadStats* stats) {
  auto reader = OpenLidarReader(path, options);
  LidarPoints all, batch;
  while (reader->ReadBatch(&batch)) all.insert(all.end(), batch.begin(), batch.end());
  EXPECT_TRUE(batch.empty());
  *stats = reader->stats();
  return all;
}

void ExpectSamePoints(const std::vector<TruePoint>& truth, const LidarPoints& points) {
  ASSERT_EQ(points.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Eigen::Vector3d got = points[i].point_in_lidar_m.cast<double>();
    ASSERT_LT((got - truth[i].point_in_lidar_m).norm(), 0.002) << "point " << i;
    ASSERT_NEAR(points[i].time_gps_sow, truth[i].time_gps_sow, 1e-6) << "point " << i;
    ASSERT_EQ(points[i].laser_id, truth[i].laser_id);
    ASSERT_EQ(points[i].intensity, truth[i].reflectivity);
    ASSERT_EQ(points[i].return_index, 0);
  }
}

LidarReaderOptions NoRangeFilter() {
  LidarReaderOptions options;
  options.min_range_m = 0.0;
  options.max_range_m = 1000.0;
  return options;
}

TEST(VelodyneRoundTrip, PointsAndTimesSurviveAcrossTheHour) {
  SyntheticCaptureOptions o;
  o.seed = 11;
  o.packets = 800;  // 1.06 s starting at 10:59:59.5
  const std::string path = "roundtrip_hour.pcap";
  const std::vector<TruePoint> truth = WriteSyntheticCapture(path, o);
  LidarReadStats stats;
  const LidarPoints points = ReadAll(path, NoRangeFilter(), &stats);
  ExpectSamePoints(truth, points);
  EXPECT_EQ(stats.time_source, "$GPRMC");
  EXPECT_EQ(stats.sensor_model, "VLP-16");
  EXPECT_EQ(stats.data_packets, 800u);
  EXPECT_EQ(stats.position_packets, 16u);
  EXPECT_EQ(stats.other_packets, 0u);
  // 2026-03-15 is a Sunday: 10:59:59.5 UTC + 18 s.
  EXPECT_NEAR(stats.first_time_gps_sow, 10 * 3600.0 + 59 * 60.0 + 59.5 + 18.0, 1e-3);
  EXPECT_GT(stats.last_time_gps_sow, 11 * 3600.0 + 18.0);  // crossed the hour
  for (std::size_t i = 1; i < points.size(); ++i) {
    ASSERT_GE(points[i].time_gps_sow, points[i - 1].time_gps_sow);
  }
  std::remove(path.c_str());
}

TEST(VelodyneRoundTrip, NmeaWinsOverASkewedCaptureClock) {
  SyntheticCaptureOptions o;
  o.seed = 12;
  o.packets = 300;
  o.pcap_clock_offset_s = 1500.0;  // 25 minutes fast: alone it would give the wrong hour
  const std::string path = "roundtrip_skewed.pcap";
  const std::vector<TruePoint> truth = WriteSyntheticCapture(path, o);
  LidarReadStats stats;
  ExpectSamePoints(truth, ReadAll(path, NoRangeFilter(), &stats));
  EXPECT_EQ(stats.time_source, "$GPRMC");
  std::remove(path.c_str());
}

TEST(VelodyneRoundTrip, WithoutNmeaThePcapClockGivesTheHour) {
  SyntheticCaptureOptions o;
  o.seed = 13;
  o.packets = 800;
  o.with_nmea = false;
  const std::string path = "roundtrip_no_nmea.pcap";
  const std::vector<TruePoint> truth = WriteSyntheticCapture(path, o);
  LidarReadStats stats;
  ExpectSamePoints(truth, ReadAll(path, NoRangeFilter(), &stats));
  EXPECT_NE(stats.time_source.find("pcap timestamps"), std::string::npos);
  EXPECT_EQ(stats.position_packets, 0u);
  std::remove(path.c_str());
}

TEST(VelodyneRoundTrip, LeapSecondsAndRangeLimitsApply) {
  SyntheticCaptureOptions o;
  o.seed = 14;
  o.packets = 100;
  o.leap_seconds = 17;
  const std::string path = "roundtrip_options.pcap";
  std::vector<TruePoint> truth = WriteSyntheticCapture(path, o);
  LidarReaderOptions options;
  options.leap_seconds = 17;
  options.min_range_m = 10.0;
  options.max_range_m = 50.0;
  std::vector<TruePoint> kept;
  for (const TruePoint& t : truth) {
    const double r = t.point_in_lidar_m.norm();
    if (r >= 10.0 && r <= 50.0) kept.push_back(t);
  }
  LidarReadStats stats;
  const LidarPoints points = ReadAll(path, options, &stats);
  // Ranges within 1 mm of a limit could fall either side after float rounding.
  ASSERT_NEAR(static_cast<double>(points.size()), static_cast<double>(kept.size()), 2.0);
  for (const LidarPoint& p : points) {
    ASSERT_GE(p.point_in_lidar_m.norm(), 10.0 - 1e-3);
    ASSERT_LE(p.point_in_lidar_m.norm(), 50.0 + 1e-3);
  }
  EXPECT_EQ(stats.points, points.size());
  std::remove(path.c_str());
}

TEST(VelodyneRoundTrip, LibpcapReadsOurFiles) {
  SyntheticCaptureOptions o;
  o.packets = 120;
  const std::string path = "roundtrip_libpcap.pcap";
  WriteSyntheticCapture(path, o);
  char errbuf[PCAP_ERRBUF_SIZE];
  pcap_t* pcap = pcap_open_offline(path.c_str(), errbuf);
  ASSERT_NE(pcap, nullptr) << errbuf;
  EXPECT_EQ(pcap_datalink(pcap), DLT_EN10MB);
  int data = 0, position = 0;
  pcap_pkthdr* header = nullptr;
  const u_char* bytes = nullptr;
  while (pcap_next_ex(pcap, &header, &bytes) == 1) {
    ASSERT_EQ(header->caplen, header->len);
    const int port = bytes[36] << 8 | bytes[37];
    if (header->caplen == 42 + 1206 && port == 2368) ++data;
    if (header->caplen == 42 + 512 && port == 8308) ++position;
  }
  pcap_close(pcap);
  EXPECT_EQ(data, 120);
  EXPECT_EQ(position, 2);  // after data packets 25 and 75
  std::remove(path.c_str());
}

// Dual-return packets (0x39): blocks 2k (last) and 2k+1 (strongest) share a firing.
TEST(VelodyneRoundTrip, DualReturnPackets) {
  const std::string path = "dual.pcap";
  {
    Vlp16DataPacket packet;
    packet.timestamp_us_past_hour = 1000000;
    for (int b = 0; b < 12; ++b) {
      packet.blocks[b].azimuth_centideg = static_cast<std::uint16_t>(1000 + 80 * (b / 2));
      for (int c = 0; c < 32; ++c) {
        const bool last = b % 2 == 0;
        // Channel 0: only one return (both blocks equal); others: last far & dim.
        packet.blocks[b].returns[c].distance_m = (c == 0 || !last) ? 10.0 : 20.0;
        packet.blocks[b].returns[c].reflectivity = (c == 0 || !last) ? 100 : 10;
      }
    }
    VelodyneDataPayload payload = EncodeVlp16DataPacket(packet);
    payload[1204] = 0x39;
    VelodynePcapWriter writer(path);
    writer.WriteDataPacket(1773572400000000LL, payload);
    Vlp16DataPacket next = packet;
    next.timestamp_us_past_hour += 664;
    for (auto& block : next.blocks) block.azimuth_centideg += 480;
    payload = EncodeVlp16DataPacket(next);
    payload[1204] = 0x39;
    writer.WriteDataPacket(1773572400000664LL, payload);
    writer.Close();
  }
  LidarReaderOptions options = NoRangeFilter();
  LidarReadStats stats;
  const LidarPoints strongest = ReadAll(path, options, &stats);
  EXPECT_EQ(strongest.size(), 2u * 6 * 32);
  for (const LidarPoint& p : strongest) {
    EXPECT_NEAR(p.point_in_lidar_m.norm(), 10.0, 1e-3);
    EXPECT_EQ(p.return_index, 0);
  }
  options.keep_second_returns = true;
  const LidarPoints both = ReadAll(path, options, &stats);
  EXPECT_EQ(both.size(), 2u * 6 * 63);
  int second = 0;
  for (std::size_t i = 0; i < both.size(); ++i) {
    if (both[i].return_index == 1) {
      ++second;
      EXPECT_NEAR(both[i].point_in_lidar_m.norm(), 20.0, 1e-3);
    }
    if (i > 0) {
      ASSERT_GE(both[i].time_gps_sow, both[i - 1].time_gps_sow);
    }
  }
  EXPECT_EQ(second, 2 * 6 * 31);
  // Both returns of a firing carry its time: dual packets span 6 firing blocks.
  EXPECT_NEAR(both.back().time_gps_sow - both.front().time_gps_sow,
              (664 + Vlp16FiringTimeOffsetUs(11, 1, 15, true)) * 1e-6, 1e-9);
  std::remove(path.c_str());
}

// Memory stays flat while streaming a longer capture (resident set, not the peak).
long ResidentKb() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * 4;
}

TEST(VelodyneRoundTrip, StreamingMemoryDoesNotGrowWithLength) {
  SyntheticCaptureOptions o;
  o.seed = 15;
  o.packets = 20000;  // 25 MB, 26.5 s
  const std::string path = "roundtrip_long.pcap";
  WriteSyntheticCapture(path, o);
  auto reader = OpenLidarReader(path, NoRangeFilter());
  LidarPoints batch;
  ASSERT_TRUE(reader->ReadBatch(&batch));
  const long after_first_kb = ResidentKb();
  std::uint64_t points = batch.size();
  while (reader->ReadBatch(&batch)) points += batch.size();
  EXPECT_GT(points, 20000u * 300);
  EXPECT_LT(ResidentKb() - after_first_kb, 4096) << "resident memory grew while streaming";
  std::remove(path.c_str());
}

}  // namespace
}  // namespace boresight

namespace boresight {
namespace {

// VLP-32C (0x28): 4 mm distance unit, lasers fire in pairs, per-laser azimuth offsets.
TEST(VelodyneModels, Vlp32cPacket) {
  const std::string path = "vlp32c.pcap";
  {
    Vlp16DataPacket packet;  // same byte layout; the product id is patched below
    packet.timestamp_us_past_hour = 2000000;
    for (int b = 0; b < 12; ++b) {
      packet.blocks[b].azimuth_centideg = static_cast<std::uint16_t>(9000 + 20 * b);
      for (int c = 0; c < 32; ++c) packet.blocks[b].returns[c].distance_m = 0.002 * 2500;
    }
    VelodyneDataPayload payload = EncodeVlp16DataPacket(packet);
    payload[1205] = 0x28;
    VelodynePcapWriter writer(path);
    writer.WriteDataPacket(1773572400000000LL, payload);
    writer.Close();
  }
  VelodynePcapDecoder decoder(path, VelodyneDecoderOptions());
  EXPECT_EQ(decoder.model(), VelodyneModel::kVlp32c);
  VelodynePacket packet;
  ASSERT_TRUE(decoder.NextPacket(&packet));
  ASSERT_EQ(packet.returns.size(), 12u * 32);
  const VelodyneReturn& laser0 = packet.returns[0];
  EXPECT_NEAR(laser0.distance_m, 2500 * 0.004, 1e-6);
  // Laser 0: -25 deg elevation, looks 1.4 deg clockwise of the firing azimuth (90 deg).
  const double alpha = DegToRad(90.0 + 1.4);
  const double omega = DegToRad(-25.0);
  const Eigen::Vector3d expected =
      10.0 * Eigen::Vector3d(std::cos(omega) * std::sin(alpha), std::cos(omega) * std::cos(alpha),
                             std::sin(omega));
  EXPECT_LT((laser0.point_in_lidar_m.cast<double>() - expected).norm(), 1e-5);
  // Channels 2 and 3 fire together, 2.304 us after channels 0 and 1.
  EXPECT_NEAR(packet.returns[3].time_us_past_hour - packet.returns[0].time_us_past_hour, 2.304,
              1e-9);
  EXPECT_DOUBLE_EQ(packet.returns[3].time_us_past_hour, packet.returns[2].time_us_past_hour);
  EXPECT_EQ(packet.returns[31].laser_id, 31);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace boresight

namespace boresight {
namespace {

// Frames split exactly at the azimuth wrap: the synthetic sensor starts at 123.45 deg and
// turns 0.40 deg per block, so the first frame holds 592 blocks and the next ones 900.
TEST(VelodyneFrames, SplitAtTheAzimuthWrap) {
  testing_support::SyntheticCaptureOptions o;
  o.seed = 21;
  o.packets = 250;  // 3000 blocks
  const std::string path = "frames.pcap";
  testing_support::WriteSyntheticCapture(path, o);
  VelodyneFrameReader reader(path, VelodyneDecoderOptions());
  std::vector<VelodyneReturn> frame;
  std::vector<std::size_t> blocks_per_frame;
  while (reader.NextFrame(&frame)) {
    ASSERT_FALSE(frame.empty());
    if (!blocks_per_frame.empty()) {
      EXPECT_LT(frame.front().azimuth_deg, 0.4f);  // a frame starts at the wrap
    }
    std::set<long> block_starts;
    for (std::size_t i = 0; i < frame.size(); ++i) {
      const VelodyneReturn& r = frame[i];
      block_starts.insert(std::lround(r.time_us_past_hour -
                                      Vlp16FiringTimeOffsetUs(0, r.channel / 16, r.channel % 16)));
      if (i > 0) {
        // Azimuth only advances, by less than a block, modulo 360 deg.
        const float step = std::fmod(r.azimuth_deg - frame[i - 1].azimuth_deg + 360.0f, 360.0f);
        ASSERT_LT(step, 0.41f) << "return " << i;
      }
    }
    blocks_per_frame.push_back(block_starts.size());
  }
  ASSERT_EQ(blocks_per_frame.size(), 4u);
  EXPECT_EQ(blocks_per_frame[0], 592u);
  EXPECT_EQ(blocks_per_frame[1], 900u);
  EXPECT_EQ(blocks_per_frame[2], 900u);
  EXPECT_EQ(blocks_per_frame[3], 3000u - 592 - 1800);
  EXPECT_EQ(reader.decoder().stats().data_packets, 250u);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace boresight

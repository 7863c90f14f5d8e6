// Decoding the real third-party captures against the answers their projects published
// (SOURCE.txt next to each file, VeloView's *.test specs).

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "core/lidar/lidar_reader.h"
#include "core/lidar/nmea.h"
#include "core/lidar/velodyne_decoder.h"

namespace boresight {
namespace {

std::string Data(const std::string& relative) {
  const std::string path = std::string(BORESIGHT_REAL_DATA_DIR) + "/" + relative;
  EXPECT_TRUE(std::ifstream(path).good()) << "missing sample data " << path;
  return path;
}

struct ExpectedPoint {
  std::size_t id;
  double x, y, z;
  int intensity;
};

std::vector<std::vector<VelodyneReturn>> ReadFrames(const std::string& pcap,
                                                    const VelodyneDecoderOptions& options,
                                                    VelodyneDecodeStats* stats = nullptr) {
  VelodyneFrameReader reader(pcap, options);
  std::vector<std::vector<VelodyneReturn>> frames;
  std::vector<VelodyneReturn> frame;
  while (reader.NextFrame(&frame)) frames.push_back(frame);
  if (stats) *stats = reader.decoder().stats();
  return frames;
}

void ExpectPoints(const std::vector<VelodyneReturn>& frame,
                  const std::vector<ExpectedPoint>& expected, double tolerance_m) {
  for (const ExpectedPoint& e : expected) {
    ASSERT_LT(e.id, frame.size());
    const VelodyneReturn& r = frame[e.id];
    EXPECT_NEAR(r.point_in_lidar_m.x(), e.x, tolerance_m) << "point " << e.id;
    EXPECT_NEAR(r.point_in_lidar_m.y(), e.y, tolerance_m) << "point " << e.id;
    EXPECT_NEAR(r.point_in_lidar_m.z(), e.z, tolerance_m) << "point " << e.id;
    EXPECT_EQ(r.intensity, e.intensity) << "point " << e.id;
    EXPECT_FALSE(r.dual);
  }
}

// VeloView Testing/monterey.test with share/HDL-32.xml.
TEST(VelodyneRealData, VeloViewMontereyHdl32e) {
  VelodyneDecoderOptions options;
  options.calibration_xml = Data("veloview-testing/calibration/HDL-32.xml");
  options.round_azimuth_like_veloview = true;
  VelodyneDecodeStats stats;
  const auto frames =
      ReadFrames(Data("veloview-testing/monterey-first-100-packets.pcap"), options, &stats);
  EXPECT_EQ(stats.model, VelodyneModel::kHdl32e);
  EXPECT_EQ(stats.data_packets, 2702u);
  EXPECT_EQ(stats.position_packets, 299u);  // VeloView TestReader1: 299 position samples
  EXPECT_EQ(stats.gprmc_sentences, 299u);
  ASSERT_EQ(frames.size(), 19u);
  EXPECT_EQ(frames[0].size(), 27649u);
  EXPECT_EQ(frames[2].size(), 49485u);
  EXPECT_EQ(frames[8].size(), 49737u);
  EXPECT_EQ(frames[11].size(), 49778u);
  EXPECT_EQ(frames[18].size(), 396u);
  // The spec prints 6 significant digits.
  ExpectPoints(frames[8],
               {{1, 0.0218793, 7.83493, -1.28724, 1},
                {4000, 4.3613, 8.19206, -1.97267, 28},
                {16000, 77.564000, -26.85900, 3.82785, 63},
                {49733, 0.00501329, 5.74481, -1.79261, 1}},
               1e-4);
}

// Without VeloView's 0.01-degree rounding the points move by at most the rounding itself
// (0.005 deg; 7 mm at the 81 m of point 16000).
TEST(VelodyneRealData, ExactAzimuthStaysWithinVeloViewRounding) {
  VelodyneDecoderOptions options;
  options.calibration_xml = Data("veloview-testing/calibration/HDL-32.xml");
  const auto frames = ReadFrames(Data("veloview-testing/monterey-first-100-packets.pcap"), options);
  ASSERT_EQ(frames.size(), 19u);
  ExpectPoints(frames[8],
               {{1, 0.0218793, 7.83493, -1.28724, 1},
                {4000, 4.3613, 8.19206, -1.97267, 28},
                {16000, 77.564000, -26.85900, 3.82785, 63},
                {49733, 0.00501329, 5.74481, -1.79261, 1}},
               0.0075);
}

// The built-in table equals VeloView's HDL-32.xml.
TEST(VelodyneRealData, BuiltInHdl32eTableMatchesXml) {
  VelodyneDecoderOptions with_xml;
  with_xml.calibration_xml = Data("veloview-testing/calibration/HDL-32.xml");
  VelodyneDecoderOptions built_in;
  VelodynePcapDecoder a(Data("rust-lidar-utils/velodyne_vlp32.pcap"), with_xml);
  VelodynePcapDecoder b(Data("rust-lidar-utils/velodyne_vlp32.pcap"), built_in);
  VelodynePacket pa, pb;
  int compared = 0;
  while (a.NextPacket(&pa)) {
    ASSERT_TRUE(b.NextPacket(&pb));
    ASSERT_EQ(pa.returns.size(), pb.returns.size());
    for (std::size_t i = 0; i < pa.returns.size(); ++i) {
      EXPECT_LT((pa.returns[i].point_in_lidar_m - pb.returns[i].point_in_lidar_m).norm(), 1e-4);
      ++compared;
    }
  }
  EXPECT_GT(compared, 10000);
}

// VeloView Testing/vlp-16.test with share/VLP-16.xml (early firmware: product id 0x21).
TEST(VelodyneRealData, VeloViewVlp16) {
  VelodyneDecoderOptions options;
  options.calibration_xml = Data("veloview-testing/calibration/VLP-16.xml");
  options.round_azimuth_like_veloview = true;
  options.model = "HDL-32E";  // must not matter: the packet period decides
  VelodyneDecodeStats stats;
  const auto frames =
      ReadFrames(Data("veloview-testing/vlp-16-test-90deg-1-50-frames.pcap"), options, &stats);
  EXPECT_EQ(stats.model, VelodyneModel::kVlp16);
  EXPECT_EQ(stats.data_packets, 1902u);
  EXPECT_EQ(stats.position_packets, 367u);
  EXPECT_NE(stats.time_source.find("pcap"), std::string::npos);
  ASSERT_EQ(frames.size(), 52u);
  EXPECT_EQ(frames[0].size(), 5736u);
  EXPECT_EQ(frames[2].size(), 13898u);
  EXPECT_EQ(frames[16].size(), 13860u);
  EXPECT_EQ(frames[51].size(), 274u);
  ExpectPoints(frames[16],
               {{0, 0.0801272, 6.04037, -1.61865, 4}, {13859, -0.0094354, 4.91462, 1.31687, 29}},
               1e-4);
  // VLP-16 laser ids 0..15 only, and the second firing sequence is half a block later.
  for (const VelodyneReturn& r : frames[16]) ASSERT_LT(r.laser_id, 16);
}

// MRPT sample: VLP-16 with PPS-locked $GPRMC 08:18:02.00 on 2016-01-21 (a Thursday).
TEST(VelodyneRealData, MrptVlp16GpsTime) {
  VelodyneDecoderOptions options;
  VelodyneDecodeStats stats;
  const auto frames =
      ReadFrames(Data("mrpt-velodyne/sample_velodyne_vlp16_gps.pcap"), options, &stats);
  EXPECT_EQ(stats.model, VelodyneModel::kVlp16);
  EXPECT_EQ(stats.data_packets, 293u);
  EXPECT_EQ(stats.position_packets, 57u);
  EXPECT_GT(stats.gprmc_sentences, 0u);
  EXPECT_EQ(stats.pps_not_locked, 0u);
  EXPECT_EQ(stats.time_source, "$GPRMC");
  // MRPT's unit test: 4 scans, i.e. 4 azimuth wraps = 5 frames counting the partial ends.
  EXPECT_EQ(frames.size(), 5u);
  const double gprmc_sow = 4 * 86400.0 + 8 * 3600.0 + 18 * 60.0 + 2.0 + 18.0;
  EXPECT_NEAR(stats.first_time_gps_sow, gprmc_sow, 1.0);
  EXPECT_GT(stats.first_time_gps_sow, gprmc_sow);
  EXPECT_NEAR(stats.last_time_gps_sow - stats.first_time_gps_sow, 0.388, 0.01);
}

// MRPT HDL-32E sample: no position packets, 3 scans.
TEST(VelodyneRealData, MrptHdl32e) {
  VelodyneDecoderOptions options;
  VelodyneDecodeStats stats;
  const auto frames = ReadFrames(Data("mrpt-velodyne/sample_velodyne_hdl32.pcap"), options, &stats);
  EXPECT_EQ(stats.model, VelodyneModel::kHdl32e);
  EXPECT_EQ(stats.data_packets, 500u);
  EXPECT_EQ(frames.size(), 4u);
  EXPECT_NE(stats.time_source.find("pcap"), std::string::npos);
}

// rust-lidar-utils "vlp32" file (an HDL-32E): $GPRMC 21:46:16 on 2012-12-11 (a Tuesday), when
// GPS - UTC was 16 s. The sensor clock (no PPS) runs ~1 s after the NMEA second.
TEST(VelodyneRealData, RustHdl32eMovingCarGpsTime) {
  LidarReaderOptions options;
  options.leap_seconds = 16;
  options.model = "VLP-16";
  auto reader = OpenLidarReader(Data("rust-lidar-utils/velodyne_vlp32.pcap"), options);
  LidarPoints batch;
  std::size_t points = 0;
  double last_time = -1.0;
  while (reader->ReadBatch(&batch)) {
    for (const LidarPoint& p : batch) {
      ASSERT_GE(p.time_gps_sow, last_time);
      last_time = p.time_gps_sow;
      ASSERT_LT(p.laser_id, 32);
      const double range = p.point_in_lidar_m.norm();
      ASSERT_GE(range, options.min_range_m - 1e-3);
      ASSERT_LE(range, options.max_range_m + 1e-3);
    }
    points += batch.size();
  }
  const LidarReadStats& stats = reader->stats();
  EXPECT_EQ(stats.sensor_model, "HDL-32E");
  EXPECT_EQ(stats.data_packets, 91u);
  EXPECT_EQ(stats.position_packets, 9u);
  EXPECT_EQ(stats.time_source, "$GPRMC");
  EXPECT_EQ(stats.points, points);
  EXPECT_GT(points, 20000u);
  const double gprmc_sow = 2 * 86400.0 + 21 * 3600.0 + 46 * 60.0 + 16.0 + 16.0;
  EXPECT_NEAR(stats.first_time_gps_sow, gprmc_sow + 1.0, 0.5);
  EXPECT_NEAR(reader->FractionRead(), 1.0, 1e-12);
}

// rust-lidar-utils VLP-16: early firmware (0x21), no NMEA, 2014-11-10.
TEST(VelodyneRealData, RustVlp16FallsBackToPcapClock) {
  LidarReaderOptions options;
  options.model = "HDL-32E";
  auto reader = OpenLidarReader(Data("rust-lidar-utils/velodyne_vlp16.pcap"), options);
  LidarPoints batch;
  while (reader->ReadBatch(&batch)) {
    for (const LidarPoint& p : batch) ASSERT_LT(p.laser_id, 16);
  }
  const LidarReadStats& stats = reader->stats();
  EXPECT_EQ(stats.sensor_model, "VLP-16");
  EXPECT_EQ(stats.data_packets, 84u);
  EXPECT_EQ(stats.position_packets, 16u);
  EXPECT_NE(stats.time_source.find("pcap timestamps"), std::string::npos);
  // 2014-11-10 was a Monday: seconds of week within that day.
  EXPECT_GE(stats.first_time_gps_sow, 86400.0);
  EXPECT_LT(stats.first_time_gps_sow, 2 * 86400.0);
}

}  // namespace
}  // namespace boresight

namespace boresight {
namespace {

TEST(VelodyneRealData, BriefReportSaysWhatWasRead) {
  auto reader = OpenLidarReader(Data("rust-lidar-utils/velodyne_vlp32.pcap"), LidarReaderOptions());
  LidarPoints batch;
  while (reader->ReadBatch(&batch)) {
  }
  const std::string report = reader->stats().BriefReport();
  EXPECT_NE(report.find("HDL-32E: 91 data + 9 position packets"), std::string::npos) << report;
  EXPECT_NE(report.find("time from $GPRMC"), std::string::npos) << report;
  EXPECT_NE(report.find("PPS not locked"), std::string::npos) << report;
}

}  // namespace
}  // namespace boresight

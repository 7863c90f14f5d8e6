#pragma once
// A synthetic VLP-16 capture with known truth, written through the public encoder: uniform
// rotation of exactly 0.40 deg per 110.592 us block (so block azimuths are whole centidegrees
// and the decoder's interpolation is exact), random ranges, $GPRMC position packets.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/geometry/pose.h"
#include "core/lidar/nmea.h"
#include "core/lidar/velodyne_writer.h"

namespace boresight {
namespace testing_support {

struct TruePoint {
  double time_gps_sow;
  Eigen::Vector3d point_in_lidar_m;
  int laser_id;
  std::uint8_t reflectivity;
};

struct SyntheticCaptureOptions {
  std::uint32_t seed = 1;
  int packets = 200;
  std::int64_t start_unix_utc_s = 1773572399;  // 2026-03-15 10:59:59 UTC
  double start_fraction_s = 0.5;               // so the capture crosses 11:00:00
  double pcap_clock_offset_s = 0.0;            // capture clock - UTC
  bool with_nmea = true;                       // one position packet every 50 data packets
  int leap_seconds = 18;
};

// Writes the capture to `path`; returns the true points (distance > 0) in firing order.
inline std::vector<TruePoint> WriteSyntheticCapture(const std::string& path,
                                                    const SyntheticCaptureOptions& o) {
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> range_m(1.0, 120.0);
  std::uniform_int_distribution<int> reflectivity(0, 255);
  std::uniform_real_distribution<double> drop(0.0, 1.0);
  const double start_utc = static_cast<double>(o.start_unix_utc_s) + o.start_fraction_s;
  const double hour_start = std::floor(start_utc / 3600.0) * 3600.0;
  std::vector<TruePoint> truth;
  VelodynePcapWriter writer(path);
  const int az0 = 12345;
  for (int i = 0; i < o.packets; ++i) {
    // Integer microseconds since the hour of the start; the packet period is 1327.104 us.
    const std::int64_t us_since_start_hour = static_cast<std::int64_t>(std::llround(
        (start_utc - hour_start) * 1e6 + i * PacketPeriodUs(VelodyneModel::kVlp16, false)));
    const double packet_utc = hour_start + us_since_start_hour * 1e-6;
    const std::uint32_t ts = static_cast<std::uint32_t>(us_since_start_hour % 3600000000LL);
    const double packet_hour = hour_start + 3600.0 * (us_since_start_hour / 3600000000LL);
    const double hour_sow = GpsSecondsOfWeekFromUnix(packet_hour, o.leap_seconds);
    Vlp16DataPacket packet;
    packet.timestamp_us_past_hour = ts;
    for (int b = 0; b < 12; ++b) {
      const int az = (az0 + 40 * (12 * i + b)) % 36000;
      packet.blocks[b].azimuth_centideg = static_cast<std::uint16_t>(az);
      for (int c = 0; c < 32; ++c) {
        Vlp16Return& r = packet.blocks[b].returns[c];
        if (drop(rng) < 0.1) continue;
        r.distance_m = std::round(range_m(rng) / 0.002) * 0.002;
        r.reflectivity = static_cast<std::uint8_t>(reflectivity(rng));
        const int sequence = c / 16;
        const int laser = c % 16;
        const double offset_us = Vlp16FiringTimeOffsetUs(b, sequence, laser);
        const double azimuth_deg =
            (az + 40.0 * (offset_us - Vlp16FiringTimeOffsetUs(b, 0, 0)) / 110.592) * 0.01;
        const double omega = DegToRad(DefaultVerticalAngleDeg(VelodyneModel::kVlp16, laser));
        const double alpha = DegToRad(azimuth_deg);
        TruePoint t;
        t.time_gps_sow = hour_sow + (ts + offset_us) * 1e-6;
        t.point_in_lidar_m =
            r.distance_m * Eigen::Vector3d(std::cos(omega) * std::sin(alpha),
                                           std::cos(omega) * std::cos(alpha), std::sin(omega));
        t.laser_id = laser;
        t.reflectivity = r.reflectivity;
        truth.push_back(t);
      }
    }
    const std::int64_t record_us =
        std::llround((packet_utc + o.pcap_clock_offset_s) * 1e6) + 200;  // network delay
    writer.WriteDataPacket(record_us, EncodeVlp16DataPacket(packet));
    if (o.with_nmea && i % 50 == 25) {
      // The receiver's sentence names the last whole UTC second.
      const double second_utc = std::floor(packet_utc);
      const std::int64_t days = static_cast<std::int64_t>(std::floor(second_utc / 86400.0));
      const std::int64_t sod = static_cast<std::int64_t>(second_utc) - days * 86400;
      GprmcFix fix;
      // Civil date from days since 1970 (test dates are in March 2026).
      fix.year = 2026;
      fix.month = 3;
      fix.day = static_cast<int>(days - DaysFromCivil(2026, 3, 1)) + 1;
      fix.hour = static_cast<int>(sod / 3600);
      fix.minute = static_cast<int>(sod / 60 % 60);
      fix.second = static_cast<double>(sod % 60);
      fix.latitude_deg = 41.178;
      fix.longitude_deg = -8.608;
      writer.WritePositionPacket(record_us + 50, EncodePositionPacket(ts, FormatGprmc(fix)));
    }
  }
  writer.Close();
  return truth;
}

}  // namespace testing_support
}  // namespace boresight

#pragma once
// Writing realistic Velodyne VLP-16 captures: packet encoders and a classic-libpcap writer.
// Output is a pure function of the input: identical calls give byte-identical files.
//
// Typical use (a simulator):
//   VelodynePcapWriter pcap(path);                        // throws Error when unwritable
//   Vlp16DataPacket packet;                               // fill timestamp, azimuths, ranges
//   pcap.WriteDataPacket(record_time_unix_us, EncodeVlp16DataPacket(packet));
//   pcap.WritePositionPacket(record_time_unix_us,
//                            EncodePositionPacket(timestamp_us, FormatGprmc(fix)));
//   pcap.Close();                                         // renames the finished file into place
// The firing time of (block, sequence, laser) is packet.timestamp_us_past_hour +
// Vlp16FiringTimeOffsetUs(block, sequence, laser) (core/lidar/velodyne_packet.h); the decoder
// interpolates the azimuth of a firing linearly in time between consecutive block azimuths.

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>

#include "core/lidar/velodyne_packet.h"

namespace boresight {

struct Vlp16Return {
  double distance_m = 0.0;        // 0 = no return; otherwise (0, 131.07] m, stored in 2 mm units
  std::uint8_t reflectivity = 0;  // calibrated reflectivity 0..255
};

struct Vlp16Block {
  std::uint16_t azimuth_centideg = 0;   // azimuth of the block's first firing, 0..35999 (0.01 deg)
  std::array<Vlp16Return, 32> returns;  // index = 16 * sequence + laser
};

// One single-return ("strongest", product VLP-16) data packet.
struct Vlp16DataPacket {
  std::uint32_t timestamp_us_past_hour = 0;  // first firing of block 0, 0..3599999999 us
  std::array<Vlp16Block, 12> blocks;
};

using VelodyneDataPayload = std::array<std::uint8_t, kVelodyneDataPacketBytes>;
using VelodynePositionPayload = std::array<std::uint8_t, kVelodynePositionPacketBytes>;

// 1206-byte UDP payload, return mode 0x37, product id 0x22. Distances are rounded to the
// nearest 2 mm. Throws Error for an azimuth >= 36000, a negative or too long distance, or a
// timestamp past the hour.
VelodyneDataPayload EncodeVlp16DataPacket(const Vlp16DataPacket& packet);

// 512-byte position-packet payload: timestamp, PPS status and the NMEA sentence (e.g. from
// FormatGprmc, core/lidar/nmea.h). Throws Error if the sentence does not fit (> 306 bytes)
// or the timestamp is past the hour.
VelodynePositionPayload EncodePositionPacket(std::uint32_t timestamp_us_past_hour,
                                             const std::string& nmea_sentence,
                                             PpsStatus pps = PpsStatus::kLocked);

// Classic libpcap file (magic a1b2c3d4, microsecond stamps, link type Ethernet). Each packet
// is Ethernet / IPv4 / UDP from 192.168.1.201 (MAC 60:76:88:00:00:01) to 255.255.255.255,
// source port = destination port, valid IPv4 header checksum, UDP checksum 0 (none).
// Writes to "<path>.partial" and renames it to `path` in Close(); a writer destroyed without
// Close() removes the partial file. Not thread-safe.
class VelodynePcapWriter {
 public:
  explicit VelodynePcapWriter(const std::string& path);
  ~VelodynePcapWriter();
  VelodynePcapWriter(const VelodynePcapWriter&) = delete;
  VelodynePcapWriter& operator=(const VelodynePcapWriter&) = delete;

  // record_time_unix_us: the pcap record timestamp (capture clock, UTC), microseconds since
  // 1970-01-01; must be >= 0 and below 2^32 s.
  void WriteDataPacket(std::int64_t record_time_unix_us, const VelodyneDataPayload& payload);
  void WritePositionPacket(std::int64_t record_time_unix_us,
                           const VelodynePositionPayload& payload);
  // Any UDP payload (up to 65507 bytes) to `port`.
  void WriteUdpPacket(std::int64_t record_time_unix_us, std::uint16_t port,
                      const std::uint8_t* payload, std::size_t size);
  // Flushes, closes and renames into place. Throws Error on I/O failure.
  void Close();

  std::uint64_t packets_written() const { return packets_written_; }
  std::uint64_t bytes_written() const { return bytes_written_; }

 private:
  void Write(const void* data, std::size_t size);

  std::string path_;
  std::string partial_path_;
  std::FILE* file_ = nullptr;
  std::uint16_t ip_identification_ = 0;
  std::uint64_t packets_written_ = 0;
  std::uint64_t bytes_written_ = 0;
};

// IPv4 header checksum (RFC 791): ones' complement of the ones' complement sum of the
// header's 16-bit words, with the checksum field set to zero.
std::uint16_t Ipv4HeaderChecksum(const std::uint8_t* header, std::size_t size);

}  // namespace boresight

#include "core/lidar/velodyne_writer.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/util/error.h"

namespace boresight {
namespace {

constexpr std::uint32_t kMicrosPerHour = 3600u * 1000000u;
constexpr std::size_t kEthernetHeaderBytes = 14;
constexpr std::size_t kIpv4HeaderBytes = 20;
constexpr std::size_t kUdpHeaderBytes = 8;
constexpr std::uint8_t kSourceMac[6] = {0x60, 0x76, 0x88, 0x00, 0x00, 0x01};
constexpr std::uint8_t kSourceIp[4] = {192, 168, 1, 201};
constexpr std::uint8_t kBroadcastIp[4] = {255, 255, 255, 255};

void WriteU16Be(std::uint16_t v, std::uint8_t* p) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v & 0xFF);
}

}  // namespace

std::uint16_t Ipv4HeaderChecksum(const std::uint8_t* header, std::size_t size) {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i + 1 < size; i += 2) {
    if (i == 10) continue;  // the checksum field itself
    sum += static_cast<std::uint32_t>(header[i] << 8 | header[i + 1]);
  }
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum & 0xFFFF);
}

VelodyneDataPayload EncodeVlp16DataPacket(const Vlp16DataPacket& packet) {
  if (packet.timestamp_us_past_hour >= kMicrosPerHour) {
    throw Error("EncodeVlp16DataPacket: timestamp " +
                std::to_string(packet.timestamp_us_past_hour) + " us is past the hour");
  }
  VelodyneDataPayload out{};
  for (int b = 0; b < kVelodyneBlocksPerPacket; ++b) {
    const Vlp16Block& block = packet.blocks[b];
    if (block.azimuth_centideg >= 36000) {
      throw Error("EncodeVlp16DataPacket: block " + std::to_string(b) + " azimuth " +
                  std::to_string(block.azimuth_centideg) + " is not below 36000 (0.01 deg)");
    }
    std::uint8_t* p = out.data() + b * kVelodyneBlockBytes;
    WriteU16Le(kVelodyneBlockFlag, p);
    WriteU16Le(block.azimuth_centideg, p + 2);
    for (int c = 0; c < kVelodyneChannelsPerBlock; ++c) {
      const Vlp16Return& r = block.returns[c];
      if (!(r.distance_m >= 0.0) || r.distance_m > 65535 * kVelodyneDistanceUnitM) {
        throw Error("EncodeVlp16DataPacket: block " + std::to_string(b) + " channel " +
                    std::to_string(c) + " distance " + std::to_string(r.distance_m) +
                    " m is outside [0, 131.07] m");
      }
      const auto units =
          static_cast<std::uint16_t>(std::lround(r.distance_m / kVelodyneDistanceUnitM));
      WriteU16Le(units, p + 4 + 3 * c);
      p[4 + 3 * c + 2] = r.reflectivity;
    }
  }
  WriteU32Le(packet.timestamp_us_past_hour, out.data() + kVelodyneTimestampOffset);
  out[kVelodyneReturnModeOffset] = static_cast<std::uint8_t>(VelodyneReturnMode::kStrongest);
  out[kVelodyneProductIdOffset] = kProductIdVlp16;
  return out;
}

VelodynePositionPayload EncodePositionPacket(std::uint32_t timestamp_us_past_hour,
                                             const std::string& nmea_sentence, PpsStatus pps) {
  if (timestamp_us_past_hour >= kMicrosPerHour) {
    throw Error("EncodePositionPacket: timestamp " + std::to_string(timestamp_us_past_hour) +
                " us is past the hour");
  }
  if (nmea_sentence.size() > kPositionNmeaMaxBytes) {
    throw Error("EncodePositionPacket: NMEA sentence of " + std::to_string(nmea_sentence.size()) +
                " bytes does not fit in " + std::to_string(kPositionNmeaMaxBytes));
  }
  VelodynePositionPayload out{};
  WriteU32Le(timestamp_us_past_hour, out.data() + kPositionTimestampOffset);
  out[kPositionPpsOffset] = static_cast<std::uint8_t>(pps);
  std::memcpy(out.data() + kPositionNmeaOffset, nmea_sentence.data(), nmea_sentence.size());
  return out;
}

VelodynePcapWriter::VelodynePcapWriter(const std::string& path)
    : path_(path), partial_path_(path + ".partial") {
  file_ = std::fopen(partial_path_.c_str(), "wb");
  if (!file_) {
    throw Error(
        FileErrorMessage(partial_path_, std::string("cannot create: ") + std::strerror(errno)));
  }
  std::uint8_t header[24];
  WriteU32Le(0xA1B2C3D4u, header);
  WriteU16Le(2, header + 4);       // version major
  WriteU16Le(4, header + 6);       // version minor
  WriteU32Le(0, header + 8);       // thiszone
  WriteU32Le(0, header + 12);      // sigfigs
  WriteU32Le(65535, header + 16);  // snaplen
  WriteU32Le(1, header + 20);      // LINKTYPE_ETHERNET
  Write(header, sizeof(header));
}

VelodynePcapWriter::~VelodynePcapWriter() {
  if (file_) {
    std::fclose(file_);
    std::remove(partial_path_.c_str());
  }
}

void VelodynePcapWriter::Write(const void* data, std::size_t size) {
  if (!file_) throw Error(FileErrorMessage(path_, "write after Close()"));
  if (std::fwrite(data, 1, size, file_) != size) {
    throw Error(FileErrorMessage(partial_path_, bytes_written_,
                                 std::string("write failed: ") + std::strerror(errno)));
  }
  bytes_written_ += size;
}

void VelodynePcapWriter::WriteDataPacket(std::int64_t record_time_unix_us,
                                         const VelodyneDataPayload& payload) {
  WriteUdpPacket(record_time_unix_us, kVelodyneDataPort, payload.data(), payload.size());
}

void VelodynePcapWriter::WritePositionPacket(std::int64_t record_time_unix_us,
                                             const VelodynePositionPayload& payload) {
  WriteUdpPacket(record_time_unix_us, kVelodynePositionPort, payload.data(), payload.size());
}

void VelodynePcapWriter::WriteUdpPacket(std::int64_t record_time_unix_us, std::uint16_t port,
                                        const std::uint8_t* payload, std::size_t size) {
  if (record_time_unix_us < 0 || record_time_unix_us / 1000000 > 0xFFFFFFFFLL) {
    throw Error(FileErrorMessage(path_, "record time " + std::to_string(record_time_unix_us) +
                                            " us is outside the pcap range"));
  }
  if (size > 65507) {
    throw Error(
        FileErrorMessage(path_, "UDP payload of " + std::to_string(size) + " bytes is too large"));
  }
  const std::size_t frame_bytes = kEthernetHeaderBytes + kIpv4HeaderBytes + kUdpHeaderBytes + size;
  std::vector<std::uint8_t> record(16 + frame_bytes, 0);
  std::uint8_t* r = record.data();
  WriteU32Le(static_cast<std::uint32_t>(record_time_unix_us / 1000000), r);
  WriteU32Le(static_cast<std::uint32_t>(record_time_unix_us % 1000000), r + 4);
  WriteU32Le(static_cast<std::uint32_t>(frame_bytes), r + 8);
  WriteU32Le(static_cast<std::uint32_t>(frame_bytes), r + 12);
  std::uint8_t* eth = r + 16;
  std::memset(eth, 0xFF, 6);  // broadcast destination
  std::memcpy(eth + 6, kSourceMac, 6);
  WriteU16Be(0x0800, eth + 12);
  std::uint8_t* ip = eth + kEthernetHeaderBytes;
  ip[0] = 0x45;  // IPv4, 5 words
  ip[1] = 0;
  WriteU16Be(static_cast<std::uint16_t>(kIpv4HeaderBytes + kUdpHeaderBytes + size), ip + 2);
  WriteU16Be(ip_identification_++, ip + 4);
  WriteU16Be(0x4000, ip + 6);  // don't fragment
  ip[8] = 64;                  // TTL
  ip[9] = 17;                  // UDP
  std::memcpy(ip + 12, kSourceIp, 4);
  std::memcpy(ip + 16, kBroadcastIp, 4);
  WriteU16Be(Ipv4HeaderChecksum(ip, kIpv4HeaderBytes), ip + 10);
  std::uint8_t* udp = ip + kIpv4HeaderBytes;
  WriteU16Be(port, udp);
  WriteU16Be(port, udp + 2);
  WriteU16Be(static_cast<std::uint16_t>(kUdpHeaderBytes + size), udp + 4);
  WriteU16Be(0, udp + 6);
  std::memcpy(udp + kUdpHeaderBytes, payload, size);
  Write(record.data(), record.size());
  ++packets_written_;
}

void VelodynePcapWriter::Close() {
  if (!file_) return;
  const bool ok = std::fflush(file_) == 0;
  std::fclose(file_);
  file_ = nullptr;
  if (!ok) {
    std::remove(partial_path_.c_str());
    throw Error(FileErrorMessage(partial_path_, "flush failed"));
  }
  if (std::rename(partial_path_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(partial_path_.c_str());
    throw Error(FileErrorMessage(path_, "cannot rename the finished capture into place: " + why));
  }
}

}  // namespace boresight

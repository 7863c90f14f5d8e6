#pragma once
// A streaming reader of classic libpcap files (our own parser: it reports the byte offset
// of every problem) and the Ethernet/IPv4/UDP unwrapping Velodyne captures need.
// Memory use is one record, whatever the file length.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace boresight {

struct PcapRecord {
  std::uint64_t file_offset = 0;  // of the 16-byte record header
  std::uint32_t time_s = 0;       // capture clock (normally UTC), s since 1970
  std::uint32_t time_subsec = 0;  // us, or ns for nanosecond files (see PcapStream)
  std::uint32_t original_bytes = 0;
  const std::uint8_t* data = nullptr;  // captured bytes, valid until the next Next()
  std::size_t captured_bytes = 0;
  double TimeUnixSeconds(bool nanosecond) const {
    return time_s + time_subsec * (nanosecond ? 1e-9 : 1e-6);
  }
};

class PcapStream {
 public:
  // Opens `path` and checks the global header. Throws Error (file, offset, problem) for a
  // missing file, a pcapng or non-pcap file, or an unsupported link type.
  explicit PcapStream(const std::string& path);
  ~PcapStream();
  PcapStream(const PcapStream&) = delete;
  PcapStream& operator=(const PcapStream&) = delete;

  // Reads the next record. False at the clean end of the file; throws Error for a truncated
  // or corrupt record. With only_udp_port != 0, records are read in full only
  // when they could be UDP to that port (others return with data == nullptr): a fast scan.
  bool Next(PcapRecord* record, std::uint16_t only_udp_port = 0);

  const std::string& path() const { return path_; }
  int link_type() const { return link_type_; }
  bool nanosecond() const { return nanosecond_; }
  std::uint64_t offset() const { return offset_; }
  std::uint64_t file_size() const { return file_size_; }

 private:
  std::uint32_t U32(const std::uint8_t* p) const;
  bool ReadExactly(void* buffer, std::size_t size);

  std::string path_;
  std::FILE* file_ = nullptr;
  bool swapped_ = false;
  bool nanosecond_ = false;
  int link_type_ = 0;
  std::uint32_t snap_length_ = 0;
  std::uint64_t offset_ = 0;
  std::uint64_t file_size_ = 0;
  std::vector<std::uint8_t> buffer_;
};

struct UdpDatagram {
  std::uint16_t source_port = 0;
  std::uint16_t destination_port = 0;
  const std::uint8_t* payload = nullptr;
  std::size_t size = 0;           // payload bytes present in the capture
  std::size_t declared_size = 0;  // payload bytes according to the UDP header
};

// Unwraps an IPv4 UDP datagram from a link-layer frame (Ethernet with optional 802.1Q tags,
// Linux cooked capture, or raw IPv4). False if the frame is not unfragmented IPv4/UDP.
bool ExtractUdp(int link_type, const std::uint8_t* frame, std::size_t size, UdpDatagram* udp);

constexpr int kLinkTypeEthernet = 1;
constexpr int kLinkTypeRaw = 101;
constexpr int kLinkTypeLinuxSll = 113;
constexpr int kLinkTypeIpv4 = 228;

}  // namespace boresight

#include "core/lidar/pcap_stream.h"

#include <cerrno>
#include <cstring>

#include "core/util/error.h"

namespace boresight {
namespace {

constexpr std::uint32_t kMaxRecordBytes = 262144;  // libpcap's MAXIMUM_SNAPLEN

std::uint16_t ReadU16Be(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] << 8 | p[1]);
}

std::string Hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%08x", v);
  return buf;
}

}  // namespace

PcapStream::PcapStream(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) {
    throw Error(FileErrorMessage(path, std::string("cannot open: ") + std::strerror(errno)));
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  if (std::fseek(file_, 0, SEEK_END) == 0) {
    const long size = std::ftell(file_);
    file_size_ = size > 0 ? static_cast<std::uint64_t>(size) : 0;
    std::fseek(file_, 0, SEEK_SET);
  }
  std::uint8_t header[24];
  if (!ReadExactly(header, sizeof(header))) {
    std::fclose(file_);
    file_ = nullptr;
    throw Error(FileErrorMessage(path, 0,
                                 "too short for a pcap file (" + std::to_string(file_size_) +
                                     " bytes, the global header alone is 24)"));
  }
  const std::uint32_t magic = static_cast<std::uint32_t>(header[0]) | header[1] << 8 |
                              header[2] << 16 | static_cast<std::uint32_t>(header[3]) << 24;
  switch (magic) {
    case 0xA1B2C3D4u:
      break;
    case 0xD4C3B2A1u:
      swapped_ = true;
      break;
    case 0xA1B23C4Du:
      nanosecond_ = true;
      break;
    case 0x4D3CB2A1u:
      swapped_ = true;
      nanosecond_ = true;
      break;
    default: {
      std::fclose(file_);
      file_ = nullptr;
      if (magic == 0x0A0D0D0Au) {
        throw Error(FileErrorMessage(path, 0,
                                     "pcapng files are not supported; convert with "
                                     "'editcap -F pcap in.pcapng out.pcap'"));
      }
      throw Error(FileErrorMessage(path, 0, "not a pcap file (magic " + Hex32(magic) + ")"));
    }
  }
  snap_length_ = U32(header + 16);
  link_type_ = static_cast<int>(U32(header + 20) & 0x0FFFFFFF);
  if (link_type_ != kLinkTypeEthernet && link_type_ != kLinkTypeRaw &&
      link_type_ != kLinkTypeLinuxSll && link_type_ != kLinkTypeIpv4) {
    std::fclose(file_);
    file_ = nullptr;
    throw Error(FileErrorMessage(path, 20,
                                 "unsupported link type " + std::to_string(link_type_) +
                                     " (need Ethernet 1, raw IP 101/228 or Linux cooked 113)"));
  }
  buffer_.reserve(2048);
}

PcapStream::~PcapStream() {
  if (file_) std::fclose(file_);
}

std::uint32_t PcapStream::U32(const std::uint8_t* p) const {
  if (swapped_) {
    return static_cast<std::uint32_t>(p[0]) << 24 | p[1] << 16 | p[2] << 8 | p[3];
  }
  return static_cast<std::uint32_t>(p[0]) | p[1] << 8 | p[2] << 16 |
         static_cast<std::uint32_t>(p[3]) << 24;
}

bool PcapStream::ReadExactly(void* buffer, std::size_t size) {
  const std::size_t got = std::fread(buffer, 1, size, file_);
  offset_ += got;
  return got == size;
}

bool PcapStream::Next(PcapRecord* record, std::uint16_t only_udp_port) {
  const std::uint64_t record_offset = offset_;
  std::uint8_t header[16];
  const std::size_t got = std::fread(header, 1, sizeof(header), file_);
  offset_ += got;
  if (got == 0) {
    if (std::ferror(file_)) {
      throw Error(FileErrorMessage(path_, record_offset, "read error"));
    }
    return false;
  }
  if (got < sizeof(header)) {
    throw Error(
        FileErrorMessage(path_, record_offset,
                         "truncated pcap record header (" + std::to_string(got) + " of 16 bytes)"));
  }
  PcapRecord r;
  r.file_offset = record_offset;
  r.time_s = U32(header);
  r.time_subsec = U32(header + 4);
  const std::uint32_t captured = U32(header + 8);
  r.original_bytes = U32(header + 12);
  const std::uint32_t subsec_limit = nanosecond_ ? 1000000000u : 1000000u;
  if (captured > kMaxRecordBytes || r.time_subsec >= subsec_limit ||
      (snap_length_ >= 64 && captured > snap_length_ && snap_length_ < kMaxRecordBytes)) {
    throw Error(FileErrorMessage(path_, record_offset,
                                 "corrupt pcap record header (captured length " +
                                     std::to_string(captured) + ", fraction " +
                                     std::to_string(r.time_subsec) + ")"));
  }
  r.captured_bytes = captured;
  if (only_udp_port != 0) {
    // Read just enough to see the UDP destination port; skip the rest.
    std::uint8_t head[64];
    const std::size_t want = captured < sizeof(head) ? captured : sizeof(head);
    if (!ReadExactly(head, want)) {
      throw Error(FileErrorMessage(
          path_, record_offset,
          "truncated pcap record (header says " + std::to_string(captured) + " bytes)"));
    }
    UdpDatagram udp;
    const bool wanted =
        ExtractUdp(link_type_, head, want, &udp) && udp.destination_port == only_udp_port;
    if (!wanted) {
      const std::uint64_t rest = captured - want;
      if (record_offset + 16 + captured > file_size_ ||
          (rest > 0 && std::fseek(file_, static_cast<long>(rest), SEEK_CUR) != 0)) {
        throw Error(FileErrorMessage(path_, record_offset,
                                     "truncated pcap record (header says " +
                                         std::to_string(captured) + " bytes, " +
                                         std::to_string(file_size_ - offset_) + " remain)"));
      }
      offset_ += rest;
      r.data = nullptr;
      *record = r;
      return true;
    }
    buffer_.assign(head, head + want);
    buffer_.resize(captured);
    if (!ReadExactly(buffer_.data() + want, captured - want)) {
      throw Error(FileErrorMessage(
          path_, record_offset,
          "truncated pcap record (header says " + std::to_string(captured) + " bytes)"));
    }
  } else {
    buffer_.resize(captured);
    if (captured > 0 && !ReadExactly(buffer_.data(), captured)) {
      throw Error(FileErrorMessage(path_, record_offset,
                                   "truncated pcap record (header says " +
                                       std::to_string(captured) + " bytes, only " +
                                       std::to_string(offset_ - record_offset - 16) + " remain)"));
    }
  }
  r.data = buffer_.data();
  *record = r;
  return true;
}

bool ExtractUdp(int link_type, const std::uint8_t* frame, std::size_t size, UdpDatagram* udp) {
  std::size_t pos = 0;
  std::uint16_t ether_type = 0;
  switch (link_type) {
    case kLinkTypeEthernet:
      if (size < 14) return false;
      ether_type = ReadU16Be(frame + 12);
      pos = 14;
      while ((ether_type == 0x8100 || ether_type == 0x88A8) && size >= pos + 4) {
        ether_type = ReadU16Be(frame + pos + 2);
        pos += 4;
      }
      if (ether_type != 0x0800) return false;
      break;
    case kLinkTypeLinuxSll:
      if (size < 16) return false;
      if (ReadU16Be(frame + 14) != 0x0800) return false;
      pos = 16;
      break;
    case kLinkTypeRaw:
    case kLinkTypeIpv4:
      pos = 0;
      break;
    default:
      return false;
  }
  if (size < pos + 20) return false;
  const std::uint8_t* ip = frame + pos;
  if ((ip[0] >> 4) != 4) return false;
  const std::size_t ihl = static_cast<std::size_t>(ip[0] & 0x0F) * 4;
  if (ihl < 20 || ip[9] != 17) return false;
  const std::uint16_t fragment = ReadU16Be(ip + 6);
  if ((fragment & 0x1FFF) != 0 || (fragment & 0x2000) != 0) return false;  // fragments
  if (size < pos + ihl + 8) return false;
  const std::uint8_t* u = ip + ihl;
  udp->source_port = ReadU16Be(u);
  udp->destination_port = ReadU16Be(u + 2);
  const std::uint16_t udp_length = ReadU16Be(u + 4);
  udp->declared_size = udp_length >= 8 ? udp_length - 8u : 0u;
  udp->payload = u + 8;
  const std::size_t present = size - (pos + ihl + 8);
  udp->size = present < udp->declared_size ? present : udp->declared_size;
  return true;
}

}  // namespace boresight

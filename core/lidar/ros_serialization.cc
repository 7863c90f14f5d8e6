#include "core/lidar/ros_serialization.h"

#include <cstdio>

namespace boresight::ros_wire {
namespace {

constexpr std::size_t kCdrHeaderBytes = 4;

bool HostIsBigEndian() {
  const std::uint16_t one = 1;
  std::uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

}  // namespace

Reader::Reader(const std::vector<std::uint8_t>& bytes, RosWire wire) : bytes_(bytes) {
  if (wire == RosWire::kRos1) return;
  if (bytes.size() < kCdrHeaderBytes) {
    throw RosDecodeError("message of " + std::to_string(bytes.size()) +
                         " bytes has no CDR encapsulation header");
  }
  if (bytes[0] != 0 || bytes[1] > 1) {
    char text[160];
    std::snprintf(text, sizeof(text),
                  "unknown CDR encapsulation 0x%02x%02x (read: 0x0000 CDR big-endian, 0x0001 CDR "
                  "little-endian)",
                  bytes[0], bytes[1]);
    throw RosDecodeError(text);
  }
  cdr_ = true;
  swap_ = (bytes[1] == 0) != HostIsBigEndian();
  at_ = kCdrHeaderBytes;
}

void Reader::Align(std::size_t n) {
  if (!cdr_ || n <= 1) return;
  const std::size_t pad = (n - (at_ - kCdrHeaderBytes) % n) % n;
  if (pad > 0) Take(pad, "alignment padding");
}

const std::uint8_t* Reader::Take(std::size_t n, const char* what) {
  if (n > bytes_.size() - at_) {
    throw RosDecodeError(std::string("message ends inside ") + what + " (byte " +
                         std::to_string(at_) + " of " + std::to_string(bytes_.size()) + ")");
  }
  const std::uint8_t* p = bytes_.data() + at_;
  at_ += n;
  return p;
}

std::uint32_t Reader::Length(std::size_t element_size, const char* what) {
  const std::uint32_t n = Read<std::uint32_t>(what);
  if (element_size > 0 && n > (bytes_.size() - at_) / element_size) {
    throw RosDecodeError(std::string(what) + ": " + std::to_string(n) +
                         " elements announced, more than the message holds");
  }
  return n;
}

std::string Reader::String(const char* what) {
  const std::uint32_t n = Length(1, what);
  const std::uint8_t* p = Take(n, what);
  std::size_t size = n;
  if (cdr_ && size > 0) {
    if (p[size - 1] != 0) {
      throw RosDecodeError(std::string(what) + ": CDR string without its terminating NUL");
    }
    --size;
  }
  return std::string(reinterpret_cast<const char*>(p), size);
}

RosTime Reader::Time(const char* what) {
  RosTime t;
  if (cdr_) {
    const std::int32_t sec = Read<std::int32_t>(what);
    if (sec < 0) throw RosDecodeError(std::string(what) + ": negative seconds");
    t.sec = static_cast<std::uint32_t>(sec);
  } else {
    t.sec = Read<std::uint32_t>(what);
  }
  t.nsec = Read<std::uint32_t>(what);
  if (cdr_ && t.nsec >= 1000000000u) {
    throw RosDecodeError(std::string(what) + ": nanosec " + std::to_string(t.nsec) +
                         " is not below 1e9");
  }
  return t;
}

RosHeader Reader::Header() {
  RosHeader h;
  if (!cdr_) h.seq = Read<std::uint32_t>("header.seq");
  h.stamp = Time("header.stamp");
  h.frame_id = String("header.frame_id");
  return h;
}

Eigen::Vector3d Reader::Vector(const char* what) {
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = Read<double>(what);
  return v;
}

Eigen::Quaterniond Reader::Quaternion(const char* what) {
  double xyzw[4];
  for (double& c : xyzw) c = Read<double>(what);
  return Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
}

void Reader::SkipDoubles(std::size_t n, const char* what) {
  Align(8);
  Take(8 * n, what);
}

void Reader::Finish(const char* type) const {
  const std::size_t left = bytes_.size() - at_;
  // CDR payloads may be padded to a multiple of 4 bytes.
  if (left == 0 || (cdr_ && left < 4)) return;
  throw RosDecodeError(std::string(type) + ": " + std::to_string(left) +
                       " bytes left over after the message (not this type?)");
}

Writer::Writer(RosWire wire) {
  if (wire == RosWire::kRos1) return;
  cdr_ = true;
  const bool big = wire == RosWire::kCdrBigEndian;
  swap_ = big != HostIsBigEndian();
  bytes = {0x00, static_cast<std::uint8_t>(big ? 0x00 : 0x01), 0x00, 0x00};
}

void Writer::Align(std::size_t n) {
  if (!cdr_ || n <= 1) return;
  const std::size_t pad = (n - (bytes.size() - kCdrHeaderBytes) % n) % n;
  bytes.insert(bytes.end(), pad, 0);
}

void Writer::String(const std::string& s) {
  Length(s.size() + (cdr_ ? 1 : 0));
  bytes.insert(bytes.end(), s.begin(), s.end());
  if (cdr_) bytes.push_back(0);
}

void Writer::Time(const RosTime& t) {
  if (cdr_) {
    Put<std::int32_t>(static_cast<std::int32_t>(t.sec));
  } else {
    Put(t.sec);
  }
  Put(t.nsec);
}

void Writer::Header(const RosHeader& h) {
  if (!cdr_) Put(h.seq);
  Time(h.stamp);
  String(h.frame_id);
}

void Writer::Vector(const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) Put(v[k]);
}

void Writer::Quaternion(const Eigen::Quaterniond& q) {
  Put(q.x());
  Put(q.y());
  Put(q.z());
  Put(q.w());
}

void Writer::Doubles(const double* values, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) Put(values[i]);
}

void Writer::ZeroDoubles(std::size_t n) {
  Align(8);
  bytes.insert(bytes.end(), 8 * n, 0);
}

}  // namespace boresight::ros_wire

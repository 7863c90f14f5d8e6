#pragma once
// The two wire formats of ROS messages, for core/lidar/ros_messages.cc:
//  - ROS 1: little-endian scalars packed without padding; strings and variable arrays as a
//    uint32 length + the elements; fixed arrays without a length; Header has a uint32 seq.
//  - ROS 2 (CDR, as rosbag2 stores it): a 4-byte encapsulation header (0x00 0x00 CDR
//    big-endian, 0x00 0x01 CDR little-endian, then two option bytes), then the fields with
//    every scalar aligned to its size (8 for float64 and int64) counted from the end of that
//    header; strings as a uint32 length that includes a terminating NUL; Header without seq;
//    Time as int32 sec + uint32 nanosec. Up to 3 bytes of trailing padding may follow.
// Both check every length against the bytes left and throw RosDecodeError.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/lidar/ros_messages.h"

namespace boresight::ros_wire {

// Reads one message's fields in order.
class Reader {
 public:
  Reader(const std::vector<std::uint8_t>& bytes, RosWire wire);

  const std::uint8_t* Take(std::size_t n, const char* what);
  template <typename T>
  T Read(const char* what) {
    Align(sizeof(T));
    T value;
    std::memcpy(&value, Take(sizeof(T), what), sizeof(T));
    if (swap_) value = Swapped(value);
    return value;
  }
  // A variable array's (or string's) length; at least element_size bytes per element must be
  // left (0: not checked).
  std::uint32_t Length(std::size_t element_size, const char* what);
  std::string String(const char* what);
  RosTime Time(const char* what);
  RosHeader Header();
  Eigen::Vector3d Vector(const char* what);
  Eigen::Quaterniond Quaternion(const char* what);
  void SkipDoubles(std::size_t n, const char* what);
  // Throws unless the message ends here (CDR: or within its trailing padding).
  void Finish(const char* type) const;
  bool cdr() const { return cdr_; }

 private:
  void Align(std::size_t n);
  template <typename T>
  static T Swapped(T value) {
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    std::memcpy(&value, b, sizeof(T));
    return value;
  }

  const std::vector<std::uint8_t>& bytes_;
  std::size_t at_ = 0;
  bool cdr_ = false;
  bool swap_ = false;
};

// Writes one message's fields in order.
class Writer {
 public:
  explicit Writer(RosWire wire);

  template <typename T>
  void Put(T value) {
    Align(sizeof(T));
    if (swap_) {
      std::uint8_t b[sizeof(T)];
      std::memcpy(b, &value, sizeof(T));
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
      bytes.insert(bytes.end(), b, b + sizeof(T));
    } else {
      const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
      bytes.insert(bytes.end(), p, p + sizeof(T));
    }
  }
  void Length(std::size_t n) { Put<std::uint32_t>(static_cast<std::uint32_t>(n)); }
  void Raw(const std::uint8_t* data, std::size_t n) { bytes.insert(bytes.end(), data, data + n); }
  void String(const std::string& s);
  void Time(const RosTime& t);
  void Header(const RosHeader& h);
  void Vector(const Eigen::Vector3d& v);
  void Quaternion(const Eigen::Quaterniond& q);
  void Doubles(const double* values, std::size_t n);
  void ZeroDoubles(std::size_t n);
  std::vector<std::uint8_t> bytes;

 private:
  void Align(std::size_t n);
  bool cdr_ = false;
  bool swap_ = false;
};

}  // namespace boresight::ros_wire

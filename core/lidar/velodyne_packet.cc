#include "core/lidar/velodyne_packet.h"

#include <algorithm>
#include <array>
#include <cctype>

namespace boresight {
namespace {

constexpr double kVlp16VerticalDeg[16] = {-15, 1, -13, 3,  -11, 5,  -9, 7,
                                          -7,  9, -5,  11, -3,  13, -1, 15};

// HDL-32E user manual, laser table (also VeloView's HDL-32.xml).
constexpr double kHdl32eVerticalDeg[32] = {
    -30.67, -9.33,  -29.33, -8.00,  -28.00, -6.67,  -26.67, -5.33,  -25.33, -4.00,  -24.00,
    -2.67,  -22.67, -1.33,  -21.33, 0.00,   -20.00, 1.33,   -18.67, 2.67,   -17.33, 4.00,
    -16.00, 5.33,   -14.67, 6.67,   -13.33, 8.00,   -12.00, 9.33,   -10.67, 10.67};

// VLP-32C user manual, laser table: vertical angle and azimuth offset, degrees.
constexpr double kVlp32cVerticalDeg[32] = {
    -25.0,  -1.0,   -1.667, -15.639, -11.31, 0.0,    -0.667, -8.843, -7.254, 0.333,  -0.333,
    -6.148, -5.333, 1.333,  0.667,   -4.0,   -4.667, 1.667,  1.0,    -3.667, -3.333, 3.333,
    2.333,  -2.667, -3.0,   7.0,     4.667,  -2.333, -2.0,   15.0,   10.333, -1.333};
constexpr double kVlp32cAzimuthOffsetDeg[32] = {
    1.4, -4.2, 1.4, -1.4, 1.4, -1.4, 4.2, -1.4, 1.4, -4.2, 1.4, -1.4, 4.2, -1.4, 4.2, -1.4,
    1.4, -4.2, 1.4, -4.2, 4.2, -1.4, 1.4, -1.4, 1.4, -1.4, 1.4, -4.2, 4.2, -1.4, 1.4, -1.4};

std::string Normalized(const std::string& name) {
  std::string out;
  for (char c : name) {
    if (c == '-' || c == '_' || c == ' ') continue;
    out.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  }
  return out;
}

}  // namespace

std::string ToString(VelodyneModel model) {
  switch (model) {
    case VelodyneModel::kVlp16:
      return "VLP-16";
    case VelodyneModel::kVlp32c:
      return "VLP-32C";
    case VelodyneModel::kHdl32e:
      return "HDL-32E";
  }
  return "unknown";
}

bool VelodyneModelFromString(const std::string& name, VelodyneModel* model) {
  const std::string n = Normalized(name);
  if (n == "VLP16" || n == "PUCK") {
    *model = VelodyneModel::kVlp16;
  } else if (n == "VLP32C" || n == "VLP32") {
    *model = VelodyneModel::kVlp32c;
  } else if (n == "HDL32E" || n == "HDL32") {
    *model = VelodyneModel::kHdl32e;
  } else {
    return false;
  }
  return true;
}

int NumLasers(VelodyneModel model) { return model == VelodyneModel::kVlp16 ? 16 : 32; }

double DistanceUnitM(VelodyneModel model) {
  return model == VelodyneModel::kVlp32c ? 0.004 : kVelodyneDistanceUnitM;
}

std::string ToString(VelodyneReturnMode mode) {
  switch (mode) {
    case VelodyneReturnMode::kStrongest:
      return "strongest";
    case VelodyneReturnMode::kLast:
      return "last";
    case VelodyneReturnMode::kDual:
      return "dual";
  }
  return "unknown";
}

double FiringTimeOffsetUs(VelodyneModel model, bool dual_return, int block, int channel) {
  const int firing_block = dual_return ? block / 2 : block;
  switch (model) {
    case VelodyneModel::kVlp16: {
      const int sequence = channel / 16;
      const int laser = channel % 16;
      return kVlp16SequencePeriodUs * (2 * firing_block + sequence) + kVlp16FiringPeriodUs * laser;
    }
    case VelodyneModel::kHdl32e:
      return kHdl32eBlockPeriodUs * firing_block + kHdl32eFiringPeriodUs * channel;
    case VelodyneModel::kVlp32c:
      return kVlp32cBlockPeriodUs * firing_block + kVlp32cFiringPeriodUs * (channel / 2);
  }
  return 0.0;
}

const VelodyneFiringTimes& FiringTimeTable(VelodyneModel model, bool dual) {
  static const std::array<VelodyneFiringTimes, 6> tables = [] {
    std::array<VelodyneFiringTimes, 6> t{};
    const VelodyneModel models[3] = {VelodyneModel::kVlp16, VelodyneModel::kVlp32c,
                                     VelodyneModel::kHdl32e};
    for (int m = 0; m < 3; ++m) {
      for (int d = 0; d < 2; ++d) {
        for (int b = 0; b < kVelodyneBlocksPerPacket; ++b) {
          for (int c = 0; c < kVelodyneChannelsPerBlock; ++c) {
            t[2 * m + d].offset_us[b][c] = FiringTimeOffsetUs(models[m], d == 1, b, c);
          }
        }
      }
    }
    return t;
  }();
  const int m = model == VelodyneModel::kVlp16 ? 0 : model == VelodyneModel::kVlp32c ? 1 : 2;
  return tables[2 * m + (dual ? 1 : 0)];
}

double Vlp16FiringTimeOffsetUs(int block, int sequence, int laser, bool dual_return) {
  return FiringTimeOffsetUs(VelodyneModel::kVlp16, dual_return, block, 16 * sequence + laser);
}

double BlockPeriodUs(VelodyneModel model) {
  switch (model) {
    case VelodyneModel::kVlp16:
      return 2.0 * kVlp16SequencePeriodUs;
    case VelodyneModel::kHdl32e:
      return kHdl32eBlockPeriodUs;
    case VelodyneModel::kVlp32c:
      return kVlp32cBlockPeriodUs;
  }
  return 0.0;
}

double PacketPeriodUs(VelodyneModel model, bool dual_return) {
  return BlockPeriodUs(model) *
         (dual_return ? kVelodyneBlocksPerPacket / 2 : kVelodyneBlocksPerPacket);
}

int LaserIdOfChannel(VelodyneModel model, int channel) {
  return model == VelodyneModel::kVlp16 ? channel % 16 : channel;
}

double DefaultVerticalAngleDeg(VelodyneModel model, int laser_id) {
  const int n = NumLasers(model);
  if (laser_id < 0 || laser_id >= n) return 0.0;
  switch (model) {
    case VelodyneModel::kVlp16:
      return kVlp16VerticalDeg[laser_id];
    case VelodyneModel::kHdl32e:
      return kHdl32eVerticalDeg[laser_id];
    case VelodyneModel::kVlp32c:
      return kVlp32cVerticalDeg[laser_id];
  }
  return 0.0;
}

double DefaultAzimuthOffsetDeg(VelodyneModel model, int laser_id) {
  if (model != VelodyneModel::kVlp32c || laser_id < 0 || laser_id >= 32) return 0.0;
  return kVlp32cAzimuthOffsetDeg[laser_id];
}

}  // namespace boresight

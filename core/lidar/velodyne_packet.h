#pragma once
// Velodyne UDP packet formats and firing timing: the one table both the decoder
// (velodyne_decoder.h) and the encoder (velodyne_writer.h) use.
//
// Data packet (UDP payload, 1206 bytes): 12 blocks of 100 bytes, each
//   uint16 LE flag 0xEEFF (bytes FF EE), uint16 LE azimuth in 0.01 deg,
//   32 x (uint16 LE distance in 2 mm units (4 mm on the VLP-32C), uint8 reflectivity);
// then uint32 LE timestamp (microseconds past the UTC hour, time of the first firing of
// block 0), a return-mode byte and a product-id byte.
// Position packet (UDP payload, 512 bytes): uint32 LE timestamp at byte 198, PPS status at
// byte 202, the NMEA $GPRMC sentence (ASCII, NUL padded) from byte 206.

#include <cstddef>
#include <cstdint>
#include <string>

namespace boresight {

constexpr std::uint16_t kVelodyneDataPort = 2368;
constexpr std::uint16_t kVelodynePositionPort = 8308;
constexpr std::size_t kVelodyneDataPacketBytes = 1206;
constexpr std::size_t kVelodynePositionPacketBytes = 512;
constexpr int kVelodyneBlocksPerPacket = 12;
constexpr int kVelodyneChannelsPerBlock = 32;
constexpr std::size_t kVelodyneBlockBytes = 100;
constexpr std::uint16_t kVelodyneBlockFlag = 0xEEFF;  // as a little-endian uint16
constexpr std::size_t kVelodyneTimestampOffset = 1200;
constexpr std::size_t kVelodyneReturnModeOffset = 1204;
constexpr std::size_t kVelodyneProductIdOffset = 1205;
constexpr std::size_t kPositionTimestampOffset = 198;
constexpr std::size_t kPositionPpsOffset = 202;
constexpr std::size_t kPositionNmeaOffset = 206;
constexpr std::size_t kPositionNmeaMaxBytes = 306;  // up to the end of the 512-byte payload
constexpr double kVelodyneDistanceUnitM = 0.002;    // VLP-16, HDL-32E (VLP-32C: 0.004)

enum class VelodyneModel { kVlp16, kVlp32c, kHdl32e };
std::string ToString(VelodyneModel model);  // "VLP-16", "VLP-32C", "HDL-32E"
// Accepts the names above (case-insensitive, '-' optional). False for anything else.
bool VelodyneModelFromString(const std::string& name, VelodyneModel* model);
int NumLasers(VelodyneModel model);  // 16 or 32
// Distance unit of the data packets, m: 2 mm, 4 mm for the VLP-32C (VeloView's distLSB_).
double DistanceUnitM(VelodyneModel model);

enum class VelodyneReturnMode : std::uint8_t { kStrongest = 0x37, kLast = 0x38, kDual = 0x39 };
std::string ToString(VelodyneReturnMode mode);

// Product-id byte (the packet's last byte).
constexpr std::uint8_t kProductIdHdl32e = 0x21;  // also sent by early VLP-16 firmware
constexpr std::uint8_t kProductIdVlp16 = 0x22;
constexpr std::uint8_t kProductIdVlp32c = 0x28;

// PPS status byte of the position packet.
enum class PpsStatus : std::uint8_t { kAbsent = 0, kSynchronizing = 1, kLocked = 2, kError = 3 };

// --- Firing timing (Velodyne user manuals, "precise timing" tables) -------------------------
// VLP-16: 16 firings 2.304 us apart, then a recharge, one sequence every 55.296 us; a block
//   holds two sequences (channels 0-15, 16-31). Dual return: blocks 2k and 2k+1 hold the two
//   returns of the same firings.
// HDL-32E: 32 lasers 1.152 us apart, one block every 46.08 us.
// VLP-32C: lasers fire in pairs (channels 2i, 2i+1 together) 2.304 us apart, one block every
//   55.296 us.
constexpr double kVlp16FiringPeriodUs = 2.304;
constexpr double kVlp16SequencePeriodUs = 55.296;
constexpr double kHdl32eFiringPeriodUs = 1.152;
constexpr double kHdl32eBlockPeriodUs = 46.08;
constexpr double kVlp32cFiringPeriodUs = 2.304;
constexpr double kVlp32cBlockPeriodUs = 55.296;

// Time of the firing of `channel` (0..31) in `block` (0..11) after the packet timestamp, us.
double FiringTimeOffsetUs(VelodyneModel model, bool dual_return, int block, int channel);
// FiringTimeOffsetUs of every block and channel, tabled once per model and return mode (the
// decoder's per-return lookup).
struct VelodyneFiringTimes {
  double offset_us[kVelodyneBlocksPerPacket][kVelodyneChannelsPerBlock];
};
const VelodyneFiringTimes& FiringTimeTable(VelodyneModel model, bool dual_return);
// VLP-16 convenience: sequence 0..1, laser 0..15 (channel = 16 * sequence + laser).
double Vlp16FiringTimeOffsetUs(int block, int sequence, int laser, bool dual_return = false);
// Time from one firing block to the next distinct one (the azimuth step's time), us.
double BlockPeriodUs(VelodyneModel model);
// Time spanned by one data packet, us (12 blocks, or 6 firings in dual-return mode).
double PacketPeriodUs(VelodyneModel model, bool dual_return);

// Laser (ring) id of `channel` in a block: VLP-16 channel % 16, else the channel itself.
int LaserIdOfChannel(VelodyneModel model, int channel);

// Factory vertical angle of laser `laser_id`, degrees (VLP-16: -15..15 in 2 deg steps,
// interleaved; HDL-32E: -30.67..10.67; VLP-32C: -25..15).
double DefaultVerticalAngleDeg(VelodyneModel model, int laser_id);
// Factory azimuth offset of the laser, degrees (non-zero for the VLP-32C only, manual table
// 9-2): the laser looks at the interpolated firing azimuth plus this offset. VeloView's XML
// stores the negated value as rotCorrection_ (laser 0: -1.4), which it subtracts.
double DefaultAzimuthOffsetDeg(VelodyneModel model, int laser_id);

// Little-endian helpers for packet bytes.
inline std::uint16_t ReadU16Le(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t ReadU32Le(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline void WriteU16Le(std::uint16_t v, std::uint8_t* p) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void WriteU32Le(std::uint32_t v, std::uint8_t* p) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

}  // namespace boresight

#pragma once
// Lower-level Velodyne pcap decoding: per-return azimuth, laser id and block, calibration
// tables (built-in or VeloView XML), GPS time, and frame (revolution) splitting the way
// VeloView does it. OpenLidarReader (lidar_reader.h) is built on this.
//
// Model detection. Product id 0x22 = VLP-16, 0x28 = VLP-32C. Id 0x21 is sent by the HDL-32E
// and by early VLP-16 firmware; the two are told apart by the data-packet period, the median
// timestamp step of consecutive data packets at the start of the file: a VLP-16 packet spans
// 12 x 110.592 = 1327.1 us, an HDL-32E packet 12 x 46.08 = 553.0 us (halved in dual-return
// mode); the nearer one wins. Only if the file has fewer than two data packets does the
// `model` option decide. Any other product id is an error.
//
// GPS time. The packet timestamp counts microseconds past the UTC hour. The hour (and date)
// comes from the $GPRMC sentences of the position packets: each data packet is placed in
// the hour that puts it nearest to the latest $GPRMC time, carried forward with the pcap
// record clock (so a capture may cross the hour). Before the first position packet the
// first $GPRMC of the file is used (found by a fast pre-scan). Without any $GPRMC the pcap
// record timestamps give the hour; stats().time_source says which. GPS = UTC + leap seconds.
// Times are GPS seconds of week; a capture crossing the GPS week boundary wraps to 0.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/lidar/lidar_reader.h"
#include "core/lidar/pcap_stream.h"
#include "core/lidar/velodyne_packet.h"

namespace boresight {

// Geometric corrections of one laser, in the VeloView XML convention (VeloView applies them
// as: a = azimuth - rotation; d = raw * unit + distance;
//   x = (d cos(v) - vo sin(v)) sin(a) - ho cos(a);  y = (d cos(v) - vo sin(v)) cos(a) + ho sin(a);
//   z = d sin(v) + vo, with v the vertical angle, vo/ho the vertical/horizontal offsets).
struct VelodyneLaserCorrection {
  double vertical_deg = 0.0;         // vertCorrection_
  double rotation_deg = 0.0;         // rotCorrection_, subtracted from the firing azimuth
  double distance_m = 0.0;           // distCorrection_ (cm in the XML), added to the range
  double vertical_offset_m = 0.0;    // vertOffsetCorrection_ (cm in the XML)
  double horizontal_offset_m = 0.0;  // horizOffsetCorrection_ (cm in the XML)
};

struct VelodyneCalibration {
  double distance_unit_m = kVelodyneDistanceUnitM;  // distLSB_ (cm in the XML)
  std::vector<VelodyneLaserCorrection> lasers;      // by laser id

  // The factory table of the model (vertical angles, VLP-32C azimuth offsets).
  static VelodyneCalibration Default(VelodyneModel model);
  // VeloView / Velodyne calibration XML (boost_serialization "DB": distLSB_, points_/px with
  // id_, rotCorrection_, vertCorrection_, distCorrection_, vertOffsetCorrection_,
  // horizOffsetCorrection_). distCorrectionX_/Y_ and the focal (intensity) terms are read
  // by VeloView only for the HDL-64 and are ignored here. Throws Error naming the file, the
  // byte offset and the problem.
  static VelodyneCalibration FromXmlFile(const std::string& path);

  // Sensor-frame point of a return: laser, firing azimuth (deg), raw distance (sensor units).
  Eigen::Vector3d PointInLidar(int laser_id, double azimuth_deg, std::uint16_t raw_distance) const;
  // The same with the laser's vertical angle's cosine and sine already taken (the decoder
  // takes them once per packet).
  Eigen::Vector3d PointInLidar(int laser_id, double azimuth_deg, std::uint16_t raw_distance,
                               double cos_vertical, double sin_vertical) const;
  // ... with the cosine and sine of the corrected azimuth (firing azimuth - rotCorrection_)
  // taken too; laser_id must be in range.
  Eigen::Vector3d PointInLidarAt(int laser_id, double cos_azimuth, double sin_azimuth,
                                 std::uint16_t raw_distance, double cos_vertical,
                                 double sin_vertical) const;
};

struct VelodyneDecoderOptions {
  std::string model = "VLP-16";  // used only when the file cannot tell (see above); "auto" = VLP-16
  std::string calibration_xml;   // VeloView XML; empty = built-in factory table
  int leap_seconds = 18;         // GPS - UTC, s (18 since 2017-01-01)
  // Round each firing's interpolated azimuth to 0.01 deg before the trigonometry, as VeloView
  // does; off = exact linear interpolation.
  bool round_azimuth_like_veloview = false;
  void Check() const;  // throws Error explaining a bad option
};

// One decoded return (zero distances are not returns and are never produced).
struct VelodyneReturn {
  double time_gps_sow = 0.0;         // GPS seconds of week at the firing, s
  double time_us_past_hour = 0.0;    // packet timestamp + firing offset, us
  Eigen::Vector3f point_in_lidar_m;  // sensor frame, m
  float distance_m = 0.0f;           // corrected range, m
  float azimuth_deg = 0.0f;          // interpolated firing azimuth, [0, 360)
  std::uint8_t intensity = 0;
  std::uint8_t laser_id = 0;
  std::uint8_t block = 0;         // 0..11 within the packet
  std::uint8_t channel = 0;       // 0..31 within the block
  std::uint8_t return_index = 0;  // 0 = strongest or only, 1 = the other (dual mode)
  bool dual = false;              // from a dual-return firing with two distinct returns
};

struct VelodynePacket {
  std::uint64_t file_offset = 0;    // of the pcap record
  double record_time_unix_s = 0.0;  // pcap record time
  std::uint32_t timestamp_us_past_hour = 0;
  VelodyneReturnMode return_mode = VelodyneReturnMode::kStrongest;
  std::array<std::uint16_t, 12> block_azimuth_centideg{};  // as sent, 0..36000
  std::vector<VelodyneReturn> returns;  // block-major, channel order within a block
};

struct VelodyneDecodeStats : LidarReadStats {
  VelodyneModel model = VelodyneModel::kVlp16;
  std::uint8_t product_id = 0;
  std::uint64_t gprmc_sentences = 0;  // valid $GPRMC decoded from position packets
  std::uint64_t pps_not_locked = 0;   // position packets whose PPS status was not "locked"
};

class VelodynePcapDecoder {
 public:
  // Opens and pre-scans the file (model, first $GPRMC). Throws Error for bad input/options.
  VelodynePcapDecoder(const std::string& path, const VelodyneDecoderOptions& options);
  ~VelodynePcapDecoder();

  // Decodes the next data packet (position packets and other traffic are consumed and
  // counted on the way). False at the end of the file. Throws Error for bad input.
  bool NextPacket(VelodynePacket* packet);

  VelodyneModel model() const { return stats_.model; }
  const VelodyneCalibration& calibration() const { return calibration_; }
  const VelodyneDecodeStats& stats() const { return stats_; }
  double FractionRead() const;

 private:
  void PreScan();
  void HandlePosition(const PcapRecord& record, const UdpDatagram& udp);
  void DecodeData(const PcapRecord& record, const UdpDatagram& udp, VelodynePacket* packet);

  std::string path_;
  VelodyneDecoderOptions options_;
  std::unique_ptr<PcapStream> stream_;
  VelodyneCalibration calibration_;
  VelodyneDecodeStats stats_;
  bool have_nmea_reference_ = false;
  double nmea_unix_s_ = 0.0;         // latest $GPRMC time
  double nmea_record_time_s_ = 0.0;  // pcap record time of its packet
};

// Decodes one 1206-byte data packet on its own (a ROS velodyne_msgs/VelodynePacket): the
// model and calibration as the pcap decoder would use them; `reference_unix_s`, any UTC time
// within +-30 min of the packet (its ROS stamp), places its "us past the hour". Throws Error
// naming `source` and `payload_offset` + the offset in the packet for a bad packet.
// packet->file_offset is payload_offset, record_time_unix_s the reference.
void DecodeVelodyneDataPacket(const std::uint8_t* payload, VelodyneModel model,
                              const VelodyneCalibration& calibration,
                              const VelodyneDecoderOptions& options, double reference_unix_s,
                              const std::string& source, std::uint64_t payload_offset,
                              VelodynePacket* packet);

// Splits the returns of a capture into frames (revolutions) as VeloView does: a new frame
// starts at the first block whose azimuth is lower than the previous block's (the azimuth
// wrap); the first frame starts with the file, the last ends with it (both usually partial).
class VelodyneFrameReader {
 public:
  VelodyneFrameReader(const std::string& path, const VelodyneDecoderOptions& options);
  // Fills *frame with the next frame's returns (in firing order). False at the end.
  bool NextFrame(std::vector<VelodyneReturn>* frame);
  const VelodynePcapDecoder& decoder() const { return decoder_; }

 private:
  VelodynePcapDecoder decoder_;
  VelodynePacket packet_;
  int next_block_ = kVelodyneBlocksPerPacket;  // first unconsumed block of packet_
  std::size_t next_return_ = 0;                // first unconsumed return of packet_
  int last_azimuth_ = -1;
  bool done_ = false;
};

}  // namespace boresight

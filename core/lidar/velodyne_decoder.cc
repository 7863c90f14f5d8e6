#include "core/lidar/velodyne_decoder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/geometry/pose.h"
#include "core/lidar/nmea.h"
#include "core/util/error.h"

namespace boresight {
namespace {

constexpr int kMaxPrescanDataPackets = 33;

// Sine and cosine of every whole azimuth in centidegrees, 0..36000 (a block's azimuth).
struct SinCosTable {
  std::vector<double> sin, cos;
};
const SinCosTable& SinCosOfCentidegrees() {
  static const SinCosTable table = [] {
    SinCosTable t;
    t.sin.resize(36001);
    t.cos.resize(36001);
    for (int k = 0; k <= 36000; ++k) {
      const double a = DegToRad(k * 0.01);
      t.sin[k] = std::sin(a);
      t.cos[k] = std::cos(a);
    }
    return t;
  }();
  return table;
}

std::string Hex8(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "0x%02x", v & 0xFF);
  return buf;
}

// --- a minimal reader for VeloView's boost_serialization XML ------------------------------

struct XmlCursor {
  const std::string& text;
  const std::string& path;
  // Finds "<tag>" at or after `from`, before `limit`; returns the position after it, or npos.
  std::size_t Open(const std::string& tag, std::size_t from, std::size_t limit) const {
    const std::string open = "<" + tag;
    std::size_t p = from;
    while (true) {
      p = text.find(open, p);
      if (p == std::string::npos || p >= limit) return std::string::npos;
      const char next = p + open.size() < text.size() ? text[p + open.size()] : '\0';
      if (next == '>' || next == ' ' || next == '\t' || next == '\n' || next == '\r') {
        const std::size_t close = text.find('>', p);
        if (close == std::string::npos) return std::string::npos;
        return close + 1;
      }
      p += open.size();
    }
  }
  std::size_t Close(const std::string& tag, std::size_t from) const {
    const std::size_t p = text.find("</" + tag + ">", from);
    if (p == std::string::npos) {
      throw Error(FileErrorMessage(path, from, "no closing </" + tag + ">"));
    }
    return p;
  }
  double Number(const std::string& tag, std::size_t from, std::size_t limit, double fallback,
                bool required) const {
    const std::size_t begin = Open(tag, from, limit);
    if (begin == std::string::npos) {
      if (required) throw Error(FileErrorMessage(path, from, "missing <" + tag + ">"));
      return fallback;
    }
    const std::size_t end = Close(tag, begin);
    const std::string value = text.substr(begin, end - begin);
    char* stop = nullptr;
    const double v = std::strtod(value.c_str(), &stop);
    while (stop && (*stop == ' ' || *stop == '\n' || *stop == '\r' || *stop == '\t')) ++stop;
    if (value.empty() || !stop || *stop != '\0' || !std::isfinite(v)) {
      throw Error(FileErrorMessage(path, begin, "<" + tag + "> is not a number: '" + value + "'"));
    }
    return v;
  }
};

}  // namespace

// --- calibration ----------------------------------------------------------------------------

VelodyneCalibration VelodyneCalibration::Default(VelodyneModel model) {
  VelodyneCalibration c;
  c.distance_unit_m = DistanceUnitM(model);
  c.lasers.resize(NumLasers(model));
  for (int i = 0; i < NumLasers(model); ++i) {
    c.lasers[i].vertical_deg = DefaultVerticalAngleDeg(model, i);
    c.lasers[i].rotation_deg = -DefaultAzimuthOffsetDeg(model, i);  // VeloView's sign
  }
  return c;
}

VelodyneCalibration VelodyneCalibration::FromXmlFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(FileErrorMessage(path, "cannot open calibration XML"));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const XmlCursor xml{text, path};
  const std::size_t db = xml.Open("DB", 0, text.size());
  if (db == std::string::npos) {
    throw Error(FileErrorMessage(path, 0, "not a Velodyne calibration XML (no <DB> element)"));
  }
  VelodyneCalibration c;
  c.distance_unit_m = xml.Number("distLSB_", db, text.size(), 0.2, false) / 100.0;
  if (!(c.distance_unit_m > 0.0 && c.distance_unit_m < 0.1)) {
    throw Error(FileErrorMessage(path, db, "implausible distLSB_"));
  }
  const std::size_t points = xml.Open("points_", db, text.size());
  if (points == std::string::npos) {
    throw Error(FileErrorMessage(path, db, "no <points_> (per-laser corrections)"));
  }
  const std::size_t points_end = xml.Close("points_", points);
  std::size_t pos = points;
  while (true) {
    const std::size_t px = xml.Open("px", pos, points_end);
    if (px == std::string::npos) break;
    const std::size_t px_end = xml.Close("px", px);
    const double id = xml.Number("id_", px, px_end, 0.0, true);
    if (id < 0 || id > 127 || id != std::floor(id)) {
      throw Error(FileErrorMessage(path, px, "laser id_ out of range"));
    }
    VelodyneLaserCorrection l;
    l.rotation_deg = xml.Number("rotCorrection_", px, px_end, 0.0, false);
    l.vertical_deg = xml.Number("vertCorrection_", px, px_end, 0.0, true);
    l.distance_m = xml.Number("distCorrection_", px, px_end, 0.0, false) / 100.0;
    l.vertical_offset_m = xml.Number("vertOffsetCorrection_", px, px_end, 0.0, false) / 100.0;
    l.horizontal_offset_m = xml.Number("horizOffsetCorrection_", px, px_end, 0.0, false) / 100.0;
    const std::size_t index = static_cast<std::size_t>(id);
    if (c.lasers.size() <= index) c.lasers.resize(index + 1);
    c.lasers[index] = l;
    pos = px_end;
  }
  if (c.lasers.empty()) throw Error(FileErrorMessage(path, points, "no <px> laser entries"));
  return c;
}

Eigen::Vector3d VelodyneCalibration::PointInLidar(int laser_id, double azimuth_deg,
                                                  std::uint16_t raw_distance) const {
  const double v = DegToRad(lasers.at(static_cast<std::size_t>(laser_id)).vertical_deg);
  return PointInLidar(laser_id, azimuth_deg, raw_distance, std::cos(v), std::sin(v));
}

Eigen::Vector3d VelodyneCalibration::PointInLidar(int laser_id, double azimuth_deg,
                                                  std::uint16_t raw_distance, double cos_vertical,
                                                  double sin_vertical) const {
  const VelodyneLaserCorrection& l = lasers.at(static_cast<std::size_t>(laser_id));
  const double a = DegToRad(azimuth_deg - l.rotation_deg);
  return PointInLidarAt(laser_id, std::cos(a), std::sin(a), raw_distance, cos_vertical,
                        sin_vertical);
}

Eigen::Vector3d VelodyneCalibration::PointInLidarAt(int laser_id, double cos_azimuth,
                                                    double sin_azimuth, std::uint16_t raw_distance,
                                                    double cos_vertical,
                                                    double sin_vertical) const {
  const VelodyneLaserCorrection& l = lasers[static_cast<std::size_t>(laser_id)];
  const double d = raw_distance * distance_unit_m + l.distance_m;
  const double xy = d * cos_vertical - l.vertical_offset_m * sin_vertical;
  return Eigen::Vector3d(xy * sin_azimuth - l.horizontal_offset_m * cos_azimuth,
                         xy * cos_azimuth + l.horizontal_offset_m * sin_azimuth,
                         d * sin_vertical + l.vertical_offset_m);
}

void VelodyneDecoderOptions::Check() const {
  VelodyneModel m;
  Require(model == "auto" || VelodyneModelFromString(model, &m),
          "lidar model: '" + model + "' is not one of auto, VLP-16, VLP-32C, HDL-32E");
  Require(leap_seconds >= 0 && leap_seconds <= 100,
          "lidar leap_seconds: " + std::to_string(leap_seconds) + " is outside 0..100 s");
}

// --- decoder --------------------------------------------------------------------------------

VelodynePcapDecoder::VelodynePcapDecoder(const std::string& path,
                                         const VelodyneDecoderOptions& options)
    : path_(path), options_(options) {
  options_.Check();
  PreScan();
  stream_ = std::make_unique<PcapStream>(path_);
  stats_.bytes_read = stream_->offset();
  if (!options_.calibration_xml.empty()) {
    calibration_ = VelodyneCalibration::FromXmlFile(options_.calibration_xml);
    if (static_cast<int>(calibration_.lasers.size()) < NumLasers(stats_.model)) {
      throw Error(FileErrorMessage(options_.calibration_xml,
                                   "has " + std::to_string(calibration_.lasers.size()) +
                                       " lasers, the " + ToString(stats_.model) + " needs " +
                                       std::to_string(NumLasers(stats_.model))));
    }
  } else {
    calibration_ = VelodyneCalibration::Default(stats_.model);
  }
}

VelodynePcapDecoder::~VelodynePcapDecoder() = default;

double VelodynePcapDecoder::FractionRead() const {
  if (!stream_ || stream_->file_size() == 0) return 1.0;
  return std::min(1.0, static_cast<double>(stream_->offset()) / stream_->file_size());
}

void VelodynePcapDecoder::PreScan() {
  PcapStream scan(path_);
  PcapRecord record;
  UdpDatagram udp;
  std::vector<double> steps_us;
  std::uint32_t last_timestamp = 0;
  bool have_last = false;
  bool dual = false;
  int data_seen = 0;
  bool have_product = false;
  std::uint64_t product_offset = 0;
  // Phase 1: the first data packets, read in full.
  while (data_seen < kMaxPrescanDataPackets && scan.Next(&record)) {
    if (!ExtractUdp(scan.link_type(), record.data, record.captured_bytes, &udp)) continue;
    if (udp.declared_size != kVelodyneDataPacketBytes || udp.size != udp.declared_size) continue;
    if (udp.destination_port != kVelodyneDataPort &&
        !(udp.payload[0] == 0xFF && udp.payload[1] == 0xEE)) {
      continue;
    }
    const std::uint8_t product = udp.payload[kVelodyneProductIdOffset];
    if (!have_product) {
      stats_.product_id = product;
      have_product = true;
      product_offset = record.file_offset + 16 +
                       static_cast<std::uint64_t>(udp.payload - record.data) +
                       kVelodyneProductIdOffset;
      dual = udp.payload[kVelodyneReturnModeOffset] ==
             static_cast<std::uint8_t>(VelodyneReturnMode::kDual);
    }
    const std::uint32_t ts = ReadU32Le(udp.payload + kVelodyneTimestampOffset);
    if (have_last && ts > last_timestamp) steps_us.push_back(ts - last_timestamp);
    last_timestamp = ts;
    have_last = true;
    ++data_seen;
  }
  VelodyneModel option_model = VelodyneModel::kVlp16;
  VelodyneModelFromString(options_.model, &option_model);
  if (!have_product) {
    stats_.model = option_model;
    stats_.notes = "no data packets; model from the options";
  } else if (stats_.product_id == kProductIdVlp16) {
    stats_.model = VelodyneModel::kVlp16;
    stats_.notes = "model VLP-16 from product id 0x22";
  } else if (stats_.product_id == kProductIdVlp32c) {
    stats_.model = VelodyneModel::kVlp32c;
    stats_.notes = "model VLP-32C from product id 0x28";
  } else if (stats_.product_id == kProductIdHdl32e) {
    if (steps_us.empty()) {
      stats_.model = option_model;
      stats_.notes =
          "product id 0x21 (HDL-32E or early VLP-16) and too few packets to time; "
          "model " +
          ToString(option_model) + " from the options";
    } else {
      std::sort(steps_us.begin(), steps_us.end());
      const double step = steps_us[steps_us.size() / 2];
      const double vlp16 = PacketPeriodUs(VelodyneModel::kVlp16, dual);
      const double hdl32 = PacketPeriodUs(VelodyneModel::kHdl32e, dual);
      stats_.model = std::fabs(std::log(step / vlp16)) < std::fabs(std::log(step / hdl32))
                         ? VelodyneModel::kVlp16
                         : VelodyneModel::kHdl32e;
      char buf[160];
      std::snprintf(buf, sizeof(buf),
                    "product id 0x21; data-packet period %.0f us -> %s (VLP-16 %.1f us, "
                    "HDL-32E %.1f us)",
                    step, ToString(stats_.model).c_str(), vlp16, hdl32);
      stats_.notes = buf;
    }
  } else {
    throw Error(FileErrorMessage(path_, product_offset,
                                 "unknown Velodyne product id " + Hex8(stats_.product_id) +
                                     " (supported: 0x21 HDL-32E / early VLP-16, 0x22 VLP-16, "
                                     "0x28 VLP-32C)"));
  }
  stats_.sensor_model = ToString(stats_.model);
  if (have_product && options_.model != "auto" && stats_.model != option_model) {
    stats_.notes += "; the file overrides the model option " + ToString(option_model);
  }
  // Phase 2: the first $GPRMC, skipping everything but position packets.
  PcapStream fast(path_);
  while (fast.Next(&record, kVelodynePositionPort)) {
    if (!record.data) continue;
    if (!ExtractUdp(fast.link_type(), record.data, record.captured_bytes, &udp)) continue;
    if (udp.declared_size != kVelodynePositionPacketBytes || udp.size != udp.declared_size) {
      continue;
    }
    const char* nmea = reinterpret_cast<const char*>(udp.payload + kPositionNmeaOffset);
    std::size_t n = 0;
    while (n < kPositionNmeaMaxBytes && nmea[n] != '\0') ++n;
    GprmcFix fix;
    if (ParseGprmc(std::string(nmea, n), &fix, nullptr) && fix.valid) {
      have_nmea_reference_ = true;
      nmea_unix_s_ = fix.UnixSeconds();
      nmea_record_time_s_ = record.TimeUnixSeconds(fast.nanosecond());
      break;
    }
  }
  stats_.time_source =
      have_nmea_reference_ ? "$GPRMC" : "pcap timestamps (no valid $GPRMC in the capture)";
}

void VelodynePcapDecoder::HandlePosition(const PcapRecord& record, const UdpDatagram& udp) {
  ++stats_.position_packets;
  if (udp.payload[kPositionPpsOffset] != static_cast<std::uint8_t>(PpsStatus::kLocked)) {
    if (stats_.pps_not_locked++ == 0) {
      stats_.notes += "; PPS not locked in some position packets (status " +
                      std::to_string(udp.payload[kPositionPpsOffset]) +
                      "): the sensor clock may drift from GPS time";
    }
  }
  const char* nmea = reinterpret_cast<const char*>(udp.payload + kPositionNmeaOffset);
  std::size_t n = 0;
  while (n < kPositionNmeaMaxBytes && nmea[n] != '\0') ++n;
  if (n == 0) return;
  GprmcFix fix;
  if (ParseGprmc(std::string(nmea, n), &fix, nullptr) && fix.valid) {
    ++stats_.gprmc_sentences;
    have_nmea_reference_ = true;
    nmea_unix_s_ = fix.UnixSeconds();
    nmea_record_time_s_ = record.TimeUnixSeconds(stream_->nanosecond());
    // The sensor repeats the last fix in every position packet until the next one.
    const double sow = GpsSecondsOfWeekFromUnix(nmea_unix_s_, options_.leap_seconds);
    std::vector<LidarGpsFix>& fixes = stats_.gps_fixes;
    if (fixes.size() < LidarReadStats::kMaxGpsFixes &&
        (fixes.empty() || fixes.back().time_gps_sow != sow)) {
      fixes.push_back({sow, fix.latitude_deg, fix.longitude_deg, fix.speed_knots / kKnotsPerMps});
    }
  }
}

bool VelodynePcapDecoder::NextPacket(VelodynePacket* packet) {
  PcapRecord record;
  UdpDatagram udp;
  while (stream_->Next(&record)) {
    stats_.bytes_read = stream_->offset();
    if (!ExtractUdp(stream_->link_type(), record.data, record.captured_bytes, &udp)) {
      ++stats_.other_packets;
      continue;
    }
    const bool looks_like_data =
        udp.declared_size == kVelodyneDataPacketBytes &&
        (udp.destination_port == kVelodyneDataPort ||
         (udp.size >= 2 && udp.payload[0] == 0xFF && udp.payload[1] == 0xEE));
    if (looks_like_data) {
      if (udp.size < udp.declared_size) {
        throw Error(FileErrorMessage(path_, record.file_offset,
                                     "data packet captured with only " + std::to_string(udp.size) +
                                         " of 1206 bytes (snap length too small?)"));
      }
      DecodeData(record, udp, packet);
      return true;
    }
    if (udp.destination_port == kVelodynePositionPort &&
        udp.declared_size == kVelodynePositionPacketBytes &&
        udp.size == kVelodynePositionPacketBytes) {
      HandlePosition(record, udp);
      continue;
    }
    ++stats_.other_packets;
  }
  stats_.bytes_read = stream_->offset();
  return false;
}

void VelodynePcapDecoder::DecodeData(const PcapRecord& record, const UdpDatagram& udp,
                                     VelodynePacket* packet) {
  const std::uint8_t* p = udp.payload;
  const std::uint64_t payload_offset =
      record.file_offset + 16 + static_cast<std::uint64_t>(udp.payload - record.data);
  const std::uint8_t product = p[kVelodyneProductIdOffset];
  if (product != stats_.product_id) {
    throw Error(FileErrorMessage(path_, payload_offset + kVelodyneProductIdOffset,
                                 "product id " + Hex8(product) + " differs from the first " +
                                     "packet's " + Hex8(stats_.product_id)));
  }
  const double record_time_unix_s = record.TimeUnixSeconds(stream_->nanosecond());
  // Hour of this packet (see the header comment).
  const double reference = have_nmea_reference_
                               ? nmea_unix_s_ + (record_time_unix_s - nmea_record_time_s_)
                               : record_time_unix_s;
  DecodeVelodyneDataPacket(p, stats_.model, calibration_, options_, reference, path_,
                           payload_offset, packet);
  packet->file_offset = record.file_offset;
  packet->record_time_unix_s = record_time_unix_s;
  ++stats_.data_packets;
  if (!packet->returns.empty()) {
    if (stats_.points == 0) stats_.first_time_gps_sow = packet->returns.front().time_gps_sow;
    stats_.last_time_gps_sow = packet->returns.back().time_gps_sow;
  }
  stats_.points += packet->returns.size();
}

void DecodeVelodyneDataPacket(const std::uint8_t* p, VelodyneModel model,
                              const VelodyneCalibration& calibration,
                              const VelodyneDecoderOptions& options, double reference_unix_s,
                              const std::string& source, std::uint64_t payload_offset,
                              VelodynePacket* packet) {
  const std::uint8_t mode_byte = p[kVelodyneReturnModeOffset];
  const bool dual = mode_byte == static_cast<std::uint8_t>(VelodyneReturnMode::kDual);
  packet->file_offset = payload_offset;
  packet->record_time_unix_s = reference_unix_s;
  packet->timestamp_us_past_hour = ReadU32Le(p + kVelodyneTimestampOffset);
  packet->return_mode = mode_byte == static_cast<std::uint8_t>(VelodyneReturnMode::kLast)
                            ? VelodyneReturnMode::kLast
                        : dual ? VelodyneReturnMode::kDual
                               : VelodyneReturnMode::kStrongest;
  packet->returns.clear();
  if (packet->timestamp_us_past_hour >= 3600u * 1000000u) {
    throw Error(FileErrorMessage(
        source, payload_offset + kVelodyneTimestampOffset,
        "timestamp " + std::to_string(packet->timestamp_us_past_hour) + " us is past the hour"));
  }
  for (int b = 0; b < kVelodyneBlocksPerPacket; ++b) {
    const std::uint8_t* block = p + b * kVelodyneBlockBytes;
    const std::uint16_t flag = ReadU16Le(block);
    if (flag != kVelodyneBlockFlag) {
      char buf[96];
      std::snprintf(buf, sizeof(buf), "data block %d has flag 0x%04x, expected 0xeeff", b, flag);
      throw Error(FileErrorMessage(source, payload_offset + b * kVelodyneBlockBytes, buf));
    }
    const std::uint16_t az = ReadU16Le(block + 2);
    if (az > 36000) {  // sensors do send 36000 for 0
      throw Error(FileErrorMessage(source, payload_offset + b * kVelodyneBlockBytes + 2,
                                   "data block " + std::to_string(b) + " azimuth " +
                                       std::to_string(az) + " is above 36000"));
    }
    packet->block_azimuth_centideg[b] = az;
  }

  // Azimuth advance per firing block: VeloView's rule, element 6 of the 11 sorted
  // block-to-block differences (robust to the wrap and, in dual mode, to the paired blocks).
  std::array<int, kVelodyneBlocksPerPacket - 1> diffs;
  for (int i = 0; i + 1 < kVelodyneBlocksPerPacket; ++i) {
    diffs[i] =
        (36000 + packet->block_azimuth_centideg[i + 1] - packet->block_azimuth_centideg[i]) % 36000;
  }
  std::sort(diffs.begin(), diffs.end());
  const int azimuth_diff = diffs[kVelodyneBlocksPerPacket / 2];

  const double reference = reference_unix_s;
  const double us = packet->timestamp_us_past_hour;
  const double hour_start = std::floor(reference / 3600.0) * 3600.0;
  double best_hour = hour_start;
  for (double shift : {-3600.0, 3600.0}) {
    if (std::fabs(hour_start + shift + us * 1e-6 - reference) <
        std::fabs(best_hour + us * 1e-6 - reference)) {
      best_hour = hour_start + shift;
    }
  }
  const double hour_sow = GpsSecondsOfWeekFromUnix(best_hour, options.leap_seconds);

  const double block_period = BlockPeriodUs(model);
  const int num_lasers = NumLasers(model);
  // Per packet: each laser's vertical cosine and sine, and each channel's azimuth step from
  // its block (a firing's time offset in its block is the channel's alone) less the laser's
  // rotation correction, with its cosine and sine. A return's azimuth is then its block's
  // (whole centidegrees: a table) plus its channel's step, its sine and cosine one angle sum:
  // two sincos per channel and packet instead of one per return.
  std::array<double, 32> cos_vertical{}, sin_vertical{};
  const int tabled = std::min({num_lasers, static_cast<int>(cos_vertical.size()),
                               static_cast<int>(calibration.lasers.size())});
  for (int laser = 0; laser < tabled; ++laser) {
    const double v = DegToRad(calibration.lasers[static_cast<std::size_t>(laser)].vertical_deg);
    cos_vertical[laser] = std::cos(v);
    sin_vertical[laser] = std::sin(v);
  }
  std::array<double, kVelodyneChannelsPerBlock> step_centideg{}, cos_step{}, sin_step{};
  std::array<int, kVelodyneChannelsPerBlock> laser_of_channel{};
  const VelodyneFiringTimes& firing_times = FiringTimeTable(model, dual);
  {
    const double t0 = firing_times.offset_us[0][0];
    for (int c = 0; c < kVelodyneChannelsPerBlock; ++c) {
      laser_of_channel[c] = LaserIdOfChannel(model, c);
      double adjustment = azimuth_diff * ((firing_times.offset_us[0][c] - t0) / block_period);
      if (options.round_azimuth_like_veloview) adjustment = std::round(adjustment);
      step_centideg[c] = adjustment;
      const int laser = laser_of_channel[c];
      if (laser >= tabled) continue;
      const double d = DegToRad(adjustment * 0.01 -
                                calibration.lasers[static_cast<std::size_t>(laser)].rotation_deg);
      cos_step[c] = std::cos(d);
      sin_step[c] = std::sin(d);
    }
  }
  const SinCosTable& block_angles = SinCosOfCentidegrees();
  packet->returns.reserve(kVelodyneBlocksPerPacket * kVelodyneChannelsPerBlock);
  for (int b = 0; b < kVelodyneBlocksPerPacket; ++b) {
    const std::uint8_t* block = p + b * kVelodyneBlockBytes;
    const int block_az = packet->block_azimuth_centideg[b];
    const double cos_block = block_angles.cos[block_az], sin_block = block_angles.sin[block_az];
    for (int c = 0; c < kVelodyneChannelsPerBlock; ++c) {
      const std::uint16_t raw = ReadU16Le(block + 4 + 3 * c);
      if (raw == 0) continue;
      const int laser = laser_of_channel[c];
      if (laser >= num_lasers) continue;
      const std::uint8_t reflectivity = block[4 + 3 * c + 2];
      const double t_offset = firing_times.offset_us[b][c];
      double az_centideg = block_az + step_centideg[c];
      while (az_centideg >= 36000.0) az_centideg -= 36000.0;
      VelodyneReturn r;
      r.time_us_past_hour = us + t_offset;
      double t = hour_sow + r.time_us_past_hour * 1e-6;
      if (t >= kSecondsPerWeek) t -= kSecondsPerWeek;
      r.time_gps_sow = t;
      r.azimuth_deg = static_cast<float>(az_centideg * 0.01);
      Eigen::Vector3d point;
      if (laser < tabled) {
        // sin(A + d), cos(A + d) from the block's A and the channel's d.
        const double sin_a = sin_block * cos_step[c] + cos_block * sin_step[c];
        const double cos_a = cos_block * cos_step[c] - sin_block * sin_step[c];
        point = calibration.PointInLidarAt(laser, cos_a, sin_a, raw, cos_vertical[laser],
                                           sin_vertical[laser]);
      } else {
        point = calibration.PointInLidar(laser, az_centideg * 0.01, raw);
      }
      r.point_in_lidar_m = point.cast<float>();
      r.distance_m = static_cast<float>(raw * calibration.distance_unit_m +
                                        calibration.lasers[laser].distance_m);
      r.intensity = reflectivity;
      r.laser_id = static_cast<std::uint8_t>(laser);
      r.block = static_cast<std::uint8_t>(b);
      r.channel = static_cast<std::uint8_t>(c);
      if (dual) {
        // Blocks 2k (last return) and 2k+1 (strongest, or second strongest when the last is
        // also the strongest) hold the same firing. Equal returns are one return; otherwise
        // the brighter one is return 0.
        const std::uint8_t* twin = p + (b ^ 1) * kVelodyneBlockBytes + 4 + 3 * c;
        const std::uint16_t twin_raw = ReadU16Le(twin);
        const std::uint8_t twin_reflectivity = twin[2];
        if (twin_raw == raw && twin_reflectivity == reflectivity) {
          if (b % 2 == 1) continue;  // reported once, from the even block
        } else if (twin_raw != 0) {
          r.dual = true;
          const bool brighter =
              reflectivity > twin_reflectivity || (reflectivity == twin_reflectivity && b % 2 == 1);
          r.return_index = brighter ? 0 : 1;
        }
      }
      packet->returns.push_back(r);
    }
  }
}

// --- frames ---------------------------------------------------------------------------------

VelodyneFrameReader::VelodyneFrameReader(const std::string& path,
                                         const VelodyneDecoderOptions& options)
    : decoder_(path, options) {}

bool VelodyneFrameReader::NextFrame(std::vector<VelodyneReturn>* frame) {
  frame->clear();
  if (done_) return false;
  bool any_block = false;
  while (true) {
    if (next_block_ >= kVelodyneBlocksPerPacket) {
      if (!decoder_.NextPacket(&packet_)) {
        done_ = true;
        return any_block;
      }
      next_block_ = 0;
      next_return_ = 0;
    }
    for (; next_block_ < kVelodyneBlocksPerPacket; ++next_block_) {
      const int az = packet_.block_azimuth_centideg[next_block_];
      if (last_azimuth_ >= 0 && az < last_azimuth_) {
        last_azimuth_ = -1;
        return true;
      }
      last_azimuth_ = az;
      any_block = true;
      while (next_return_ < packet_.returns.size() &&
             packet_.returns[next_return_].block == next_block_) {
        frame->push_back(packet_.returns[next_return_++]);
      }
    }
  }
}

}  // namespace boresight

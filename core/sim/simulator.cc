#include "core/sim/simulator.h"

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/flight/flight_manifest.h"
#include "core/geometry/geodesy.h"
#include "core/lidar/nmea.h"
#include "core/lidar/velodyne_packet.h"
#include "core/lidar/velodyne_writer.h"
#include "core/nav/sbet.h"
#include "core/sim/random.h"
#include "core/sim/ray_caster.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

constexpr std::int64_t kMicrosPerHour = 3600ll * 1000000ll;
// Independent random streams drawn from the one user seed.
constexpr std::uint64_t kRangeNoiseStream = 1;
constexpr std::uint64_t kInsNoiseStream = 2;
constexpr std::uint64_t kLineBiasStream = 3;
constexpr std::uint64_t kInsDriftStream = 4;

// Civil date of a day count since 1970-01-01 (H. Hinnant's algorithm).
void CivilFromDays(std::int64_t z, int* year, int* month, int* day) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const std::int64_t doe = z - era * 146097;
  const std::int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const std::int64_t mp = (5 * doy + 2) / 153;
  *day = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  *month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  *year = static_cast<int>(yoe + era * 400 + (*month <= 2 ? 1 : 0));
}

std::int64_t FloorDiv(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

// Per-line INS position bias, blended linearly through the turns.
class LineBias {
 public:
  LineBias(const FlightPath& path, double sigma_m, std::uint64_t seed)
      : intervals_(path.line_intervals()) {
    SimRandom rng(seed, kLineBiasStream);
    for (size_t i = 0; i < intervals_.size(); ++i) {
      Eigen::Vector3d b;
      for (int k = 0; k < 3; ++k) b[k] = rng.Gaussian(sigma_m);
      biases_.push_back(sigma_m > 0.0 ? b : Eigen::Vector3d::Zero());
    }
  }
  Eigen::Vector3d At(double t) const {
    if (t <= intervals_.front().end_s) return biases_.front();
    for (size_t i = 1; i < intervals_.size(); ++i) {
      if (t < intervals_[i].start_s) {
        const double u =
            (t - intervals_[i - 1].end_s) / (intervals_[i].start_s - intervals_[i - 1].end_s);
        return (1.0 - u) * biases_[i - 1] + u * biases_[i];
      }
      if (t <= intervals_[i].end_s) return biases_[i];
    }
    return biases_.back();
  }
  const std::vector<Eigen::Vector3d>& biases() const { return biases_; }

 private:
  std::vector<LineInterval> intervals_;
  std::vector<Eigen::Vector3d> biases_;
};

void EmitExtrinsics(YAML::Emitter* out, const Extrinsics& e) {
  *out << YAML::Flow << YAML::BeginMap;
  for (int i = 0; i < 6; ++i) {
    *out << YAML::Key << Extrinsics::ParameterName(i) << YAML::Value << FormatDouble(e[i]);
  }
  *out << YAML::EndMap;
}

std::string TruthYaml(const SimulationOptions& options, const FlightPath& path,
                      const SimulationTimeBase& base, const SimulationSummary& summary,
                      const LineBias& bias) {
  YAML::Emitter out;
  out << YAML::Comment(
      "Truth of a simulated flight (boresight simulate). Extrinsics are "
      "body_from_lidar, Z-Y-X angles in degrees, lever arm in metres.");
  out << YAML::BeginMap;
  out << YAML::Key << "body_from_lidar" << YAML::Value;
  EmitExtrinsics(&out, options.truth_body_from_lidar);
  out << YAML::Key << "initial_body_from_lidar" << YAML::Value;
  EmitExtrinsics(&out, options.initial_body_from_lidar);
  out << YAML::Key << "simulation" << YAML::Value << YAML::BeginMap;
  for (const SimulationKnob& knob : SimulationKnobs(options)) {
    out << YAML::Key << knob.name << YAML::Value << knob.value;
  }
  out << YAML::EndMap;
  out << YAML::Key << "derived" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "gps_week" << YAML::Value << base.gps_week;
  out << YAML::Key << "start_gps_sow" << YAML::Value << FormatDouble(base.start_gps_sow);
  out << YAML::Key << "start_unix_s" << YAML::Value << base.start_unix_s;
  out << YAML::Key << "flight_duration_s" << YAML::Value << FormatDouble(summary.flight_duration_s);
  out << YAML::Key << "lidar_clock_minus_gps_s" << YAML::Value
      << FormatDouble(options.clock_offset_s);
  out << YAML::Key << "correct_lidar_time_offset_s" << YAML::Value
      << FormatDouble(0.0 - options.clock_offset_s);
  out << YAML::Key << "mean_ins_attitude_error_deg" << YAML::Value << YAML::Flow << YAML::BeginMap
      << YAML::Key << "roll_deg" << YAML::Value << FormatDouble(summary.mean_ins_roll_error_deg)
      << YAML::Key << "pitch_deg" << YAML::Value << FormatDouble(summary.mean_ins_pitch_error_deg)
      << YAML::Key << "heading_deg" << YAML::Value
      << FormatDouble(summary.mean_ins_heading_error_deg) << YAML::EndMap;
  out << YAML::Key << "local_origin" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
      << "latitude_deg" << YAML::Value << FormatDouble(options.latitude_deg) << YAML::Key
      << "longitude_deg" << YAML::Value << FormatDouble(options.longitude_deg) << YAML::Key
      << "height_m" << YAML::Value << FormatDouble(options.ground_height_m) << YAML::EndMap;
  out << YAML::Key << "points" << YAML::Value << summary.points;
  out << YAML::Key << "firings" << YAML::Value << summary.firings;
  out << YAML::Key << "scene_triangles" << YAML::Value << summary.scene_triangles;
  out << YAML::Key << "lines" << YAML::Value << YAML::BeginSeq;
  const auto lines = BuildFlightLines(options);
  for (size_t i = 0; i < lines.size(); ++i) {
    const LineInterval& interval = path.line_intervals()[i];
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "start_en_m" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << FormatDouble(lines[i].start_en_m.x()) << FormatDouble(lines[i].start_en_m.y())
        << YAML::EndSeq;
    out << YAML::Key << "end_en_m" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << FormatDouble(lines[i].end_en_m.x()) << FormatDouble(lines[i].end_en_m.y())
        << YAML::EndSeq;
    out << YAML::Key << "height_m" << YAML::Value << FormatDouble(lines[i].height_m);
    out << YAML::Key << "start_gps_sow" << YAML::Value
        << FormatDouble(base.start_gps_sow + interval.start_s);
    out << YAML::Key << "end_gps_sow" << YAML::Value
        << FormatDouble(base.start_gps_sow + interval.end_s);
    out << YAML::Key << "ins_bias_enu_m" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << FormatDouble(bias.biases()[i].x()) << FormatDouble(bias.biases()[i].y())
        << FormatDouble(bias.biases()[i].z()) << YAML::EndSeq;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  out << YAML::EndMap;
  if (!out.good()) throw Error("truth.yaml: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

void Report(ProgressSink* progress, const std::string& stage, double fraction) {
  if (!progress) return;
  progress->Update(stage, fraction);
  if (progress->IsCancelRequested()) throw Cancelled{};
}

Extrinsics ReadExtrinsics(const YAML::Node& node, const std::string& path, const std::string& key) {
  if (!node || !node.IsMap()) throw Error(FileErrorMessage(path, "missing map '" + key + "'"));
  Extrinsics e;
  for (int i = 0; i < 6; ++i) {
    const YAML::Node value = node[Extrinsics::ParameterName(i)];
    try {
      if (!value) throw YAML::Exception(YAML::Mark::null_mark(), "missing");
      e[i] = value.as<double>();
    } catch (const YAML::Exception&) {
      throw Error(FileErrorMessage(
          path, "'" + key + "." + Extrinsics::ParameterName(i) + "' is missing or not a number"));
    }
  }
  return e;
}

}  // namespace

SimulationTruth ReadSimulationTruth(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(ReadWholeFile(path));
  } catch (const YAML::Exception& e) {
    throw Error(FileErrorMessage(path, std::string("not valid YAML: ") + e.what()));
  }
  if (!root.IsMap()) throw Error(FileErrorMessage(path, "not a truth.yaml (no top-level map)"));
  SimulationTruth truth;
  truth.body_from_lidar = ReadExtrinsics(root["body_from_lidar"], path, "body_from_lidar");
  truth.initial_body_from_lidar =
      ReadExtrinsics(root["initial_body_from_lidar"], path, "initial_body_from_lidar");
  const YAML::Node simulation = root["simulation"];
  if (!simulation || !simulation.IsMap()) {
    throw Error(FileErrorMessage(path, "missing map 'simulation'"));
  }
  for (const auto& item : simulation) {
    const std::string key = item.first.as<std::string>();
    if (!item.second.IsScalar()) {
      throw Error(FileErrorMessage(path, "'simulation." + key + "' is not a scalar"));
    }
    try {
      SetSimulationKnob(key, item.second.as<std::string>(), &truth.options);
    } catch (const Error& e) {
      throw Error(FileErrorMessage(path, e.what()));
    }
  }
  truth.options.Check();
  const SimulationTimeBase base = TimeBase(truth.options);
  truth.gps_week = base.gps_week;
  truth.start_gps_sow = base.start_gps_sow;
  return truth;
}

std::string SimulationSummary::BriefReport() const {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  out << "simulated " << flight_duration_s << " s of flight: " << points << " points of " << firings
      << " firings (" << data_packets << " data + " << position_packets << " position packets), "
      << sbet_records << " SBET records, scene of " << scene_triangles << " triangles, in "
      << wall_time_s << " s";
  if (wall_time_s > 0) out << " (" << static_cast<long long>(firings / wall_time_s) << " rays/s)";
  out << "\n  " << pcap_path << " (" << pcap_bytes << " bytes)\n  " << sbet_path << " ("
      << sbet_bytes << " bytes)\n  " << manifest_path << "\n  " << truth_path;
  return out.str();
}

SimulationSummary SimulateFlight(const SimulationOptions& options, const std::string& out_dir,
                                 ProgressSink* progress) {
  options.Check();
  const auto wall_start = std::chrono::steady_clock::now();
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw Error(FileErrorMessage(out_dir, "cannot create the output folder: " + ec.message()));
  }
  SimulationSummary summary;
  summary.out_dir = out_dir;
  summary.pcap_path = (fs::path(out_dir) / "lidar.pcap").string();
  summary.sbet_path = (fs::path(out_dir) / "trajectory.out").string();
  summary.manifest_path = (fs::path(out_dir) / "flight.yaml").string();
  summary.truth_path = (fs::path(out_dir) / "truth.yaml").string();

  Report(progress, "building the scene", 0.0);
  const Scene scene = BuildScene(options);
  const RayCaster caster(scene);
  summary.scene_triangles = scene.size();
  const FlightPath path = BuildFlightPath(options);
  const double duration_s = SimulatedDuration(options, path);
  summary.flight_duration_s = duration_s;
  const SimulationTimeBase base = TimeBase(options);
  if (base.start_gps_sow - 2.0 < 0.0 || base.start_gps_sow + duration_s + 2.0 >= kSecondsPerWeek) {
    throw Error("simulation: the flight would cross a GPS week boundary; choose another start_utc");
  }
  const LocalTangentFrame frame(Geodetic{DegToRad(options.latitude_deg),
                                         DegToRad(options.longitude_deg), options.ground_height_m});

  // ---- LiDAR -----------------------------------------------------------------------------
  const Rigid3d body_from_lidar = options.truth_body_from_lidar.ToBodyFromLidar();
  double cos_elevation[16], sin_elevation[16];
  for (int laser = 0; laser < 16; ++laser) {
    const double e = DegToRad(DefaultVerticalAngleDeg(VelodyneModel::kVlp16, laser));
    cos_elevation[laser] = std::cos(e);
    sin_elevation[laser] = std::sin(e);
  }
  double firing_offset_us[kVelodyneBlocksPerPacket][kVelodyneChannelsPerBlock];
  for (int b = 0; b < kVelodyneBlocksPerPacket; ++b) {
    for (int c = 0; c < kVelodyneChannelsPerBlock; ++c) {
      firing_offset_us[b][c] = FiringTimeOffsetUs(VelodyneModel::kVlp16, false, b, c);
    }
  }
  const double packet_period_us = PacketPeriodUs(VelodyneModel::kVlp16, false);
  const std::int64_t packet_count =
      static_cast<std::int64_t>(std::floor(duration_s * 1e6 / packet_period_us));
  const std::int64_t start_unix_us = base.start_unix_s * 1000000ll;
  // The LiDAR clock (its timestamps and its $GPRMC) runs clock_offset_s ahead of GPS time.
  const std::int64_t lidar_base_us = start_unix_us + std::llround(options.clock_offset_s * 1e6);
  const double spin_deg_per_s = 360.0 * options.spin_rate_hz;
  const double position_period_us = 1e6 / options.position_packet_rate_hz;
  SimRandom range_rng(options.seed, kRangeNoiseStream);

  VelodynePcapWriter pcap(summary.pcap_path);
  std::int64_t next_position = 0;
  // Flight time of a LiDAR-clock instant (whole microseconds + a fraction, kept apart so that
  // no precision is lost to the size of Unix times).
  auto lidar_to_true_s = [&](std::int64_t lidar_unix_us, double extra_us) {
    return (static_cast<double>(lidar_unix_us - start_unix_us) + extra_us) * 1e-6 -
           options.clock_offset_s;
  };
  // Writes the position packets due up to (and including) lidar-clock time `until_us`.
  auto write_position_packets = [&](std::int64_t until_us) {
    for (;;) {
      const std::int64_t at_us =
          lidar_base_us + std::llround(static_cast<double>(next_position) * position_period_us);
      if (at_us > until_us) return;
      // The fix of the last PPS (whole UTC second on the LiDAR clock).
      const std::int64_t pps_s = FloorDiv(at_us, 1000000);
      const double pps_true_s = lidar_to_true_s(pps_s * 1000000, 0.0);
      const TruePose pose = path.Evaluate(pps_true_s);
      const Geodetic geo = frame.GeodeticFromLocal(pose.position_local_m);
      GprmcFix fix;
      CivilFromDays(FloorDiv(pps_s, 86400), &fix.year, &fix.month, &fix.day);
      const std::int64_t second_of_day = pps_s - FloorDiv(pps_s, 86400) * 86400;
      fix.hour = static_cast<int>(second_of_day / 3600);
      fix.minute = static_cast<int>((second_of_day / 60) % 60);
      fix.second = static_cast<double>(second_of_day % 60);
      fix.valid = true;
      fix.latitude_deg = RadToDeg(geo.latitude_rad);
      fix.longitude_deg = RadToDeg(geo.longitude_rad);
      const Eigen::Vector3d v = pose.velocity_local_mps;
      fix.speed_knots = std::hypot(v.x(), v.y()) * kKnotsPerMps;
      double course = RadToDeg(std::atan2(v.x(), v.y()));
      if (course < 0) course += 360.0;
      fix.course_deg = course;
      const std::uint32_t stamp =
          static_cast<std::uint32_t>(at_us - FloorDiv(at_us, kMicrosPerHour) * kMicrosPerHour);
      pcap.WritePositionPacket(at_us, EncodePositionPacket(stamp, FormatGprmc(fix)));
      ++summary.position_packets;
      ++next_position;
    }
  };

  Vlp16DataPacket packet;
  for (std::int64_t k = 0; k < packet_count; ++k) {
    if (k % 256 == 0) {
      Report(progress, "simulating lidar.pcap", 0.9 * static_cast<double>(k) / packet_count);
    }
    const std::int64_t stamp_unix_us =
        lidar_base_us + std::llround(static_cast<double>(k) * packet_period_us);
    packet.timestamp_us_past_hour = static_cast<std::uint32_t>(
        stamp_unix_us - FloorDiv(stamp_unix_us, kMicrosPerHour) * kMicrosPerHour);
    for (int b = 0; b < kVelodyneBlocksPerPacket; ++b) {
      Vlp16Block& block = packet.blocks[b];
      for (int c = 0; c < kVelodyneChannelsPerBlock; ++c) {
        const double t = lidar_to_true_s(stamp_unix_us, firing_offset_us[b][c]);
        double azimuth_deg = std::fmod(options.start_azimuth_deg + spin_deg_per_s * t, 360.0);
        if (azimuth_deg < 0) azimuth_deg += 360.0;
        if (c == 0) {
          block.azimuth_centideg =
              static_cast<std::uint16_t>(std::llround(azimuth_deg * 100.0) % 36000);
        }
        const int laser = LaserIdOfChannel(VelodyneModel::kVlp16, c);
        const double a = DegToRad(azimuth_deg);
        const Eigen::Vector3d dir_lidar(cos_elevation[laser] * std::sin(a),
                                        cos_elevation[laser] * std::cos(a), sin_elevation[laser]);
        Eigen::Vector3d body_in_local;
        Eigen::Matrix3d local_from_body;
        path.EvaluatePose(t, &body_in_local, &local_from_body);
        const Eigen::Vector3d origin =
            body_in_local + local_from_body * body_from_lidar.translation;
        const Eigen::Vector3d dir = local_from_body * (body_from_lidar.rotation * dir_lidar);
        ++summary.firings;
        RayHit hit;
        Vlp16Return& ret = block.returns[c];
        if (caster.Cast(origin, dir, options.min_range_m, options.max_range_m, &hit)) {
          const double range = hit.range_m + range_rng.Gaussian(options.range_noise_m);
          if (range > options.min_range_m && range < 131.0) {
            ret.distance_m = range;
            const double reflectivity =
                255.0 * scene.info(hit.triangle).reflectivity * (0.3 + 0.7 * hit.cos_incidence);
            ret.reflectivity = static_cast<std::uint8_t>(std::clamp(reflectivity, 1.0, 255.0));
            ++summary.points;
            continue;
          }
        }
        ret.distance_m = 0.0;
        ret.reflectivity = 0;
      }
    }
    // Sent once its last firing is done.
    const std::int64_t record_us = stamp_unix_us + std::llround(packet_period_us);
    write_position_packets(record_us);
    pcap.WriteDataPacket(record_us, EncodeVlp16DataPacket(packet));
    ++summary.data_packets;
  }
  pcap.Close();
  summary.pcap_bytes = pcap.bytes_written();

  // ---- INS (SBET) ------------------------------------------------------------------------
  Report(progress, "writing trajectory.out", 0.9);
  const LineBias bias(path, options.line_bias_sigma_m, options.seed);
  SimRandom ins_rng(options.seed, kInsNoiseStream);
  std::vector<NavRecord> records;
  const double rate = options.sbet_rate_hz;
  // One second of INS before the first and after the last LiDAR firing, on whole multiples
  // of the record period in GPS time.
  const std::int64_t first =
      static_cast<std::int64_t>(std::ceil((base.start_gps_sow - 1.0) * rate));
  const std::int64_t last =
      static_cast<std::int64_t>(std::floor((base.start_gps_sow + duration_s + 1.0) * rate));
  records.reserve(static_cast<size_t>(last - first + 1));
  const double sigma_rp = DegToRad(options.ins_sigma_roll_pitch_deg);
  const double sigma_heading = DegToRad(options.ins_sigma_heading_deg);
  // White noise, or a first-order Gauss-Markov process with the same sigma when a
  // correlation time is given: e_k = phi e_{k-1} + sqrt(1 - phi^2) sigma w_k.
  const double phi = options.ins_correlation_time_s > 0.0
                         ? std::exp(-1.0 / (rate * options.ins_correlation_time_s))
                         : 0.0;
  const double innovation = std::sqrt(1.0 - phi * phi);
  const double sigmas[6] = {options.ins_sigma_horizontal_m,
                            options.ins_sigma_horizontal_m,
                            options.ins_sigma_vertical_m,
                            sigma_rp,
                            sigma_rp,
                            sigma_heading};
  double noise[6];
  for (int k = 0; k < 6; ++k) noise[k] = ins_rng.Gaussian(sigmas[k]);
  // The wandering errors: their own stream, so that the white noise stays what it was.
  SimRandom drift_rng(options.seed, kInsDriftStream);
  const double drift_phi = std::exp(-1.0 / (rate * options.ins_drift_correlation_time_s));
  const double drift_innovation = std::sqrt(1.0 - drift_phi * drift_phi);
  const double drift_sigmas[6] = {options.ins_drift_sigma_horizontal_m,
                                  options.ins_drift_sigma_horizontal_m,
                                  options.ins_drift_sigma_vertical_m,
                                  DegToRad(options.ins_drift_sigma_roll_pitch_deg),
                                  DegToRad(options.ins_drift_sigma_roll_pitch_deg),
                                  DegToRad(options.ins_drift_sigma_heading_deg)};
  bool drift_on = false;
  for (double s : drift_sigmas) drift_on = drift_on || s > 0;
  double drift[6] = {0, 0, 0, 0, 0, 0};
  if (drift_on) {
    for (int k = 0; k < 6; ++k) drift[k] = drift_rng.Gaussian(drift_sigmas[k]);
  }
  double attitude_error_sum[3] = {0, 0, 0};
  std::size_t attitude_error_count = 0;
  for (std::int64_t i = first; i <= last; ++i) {
    const double sow = static_cast<double>(i) / rate;
    const double t = sow - base.start_gps_sow;
    const TruePose pose = path.Evaluate(t);
    Eigen::Vector3d p = pose.position_local_m + bias.At(t);
    if (i > first) {
      for (int k = 0; k < 6; ++k) {
        noise[k] = phi * noise[k] + innovation * ins_rng.Gaussian(sigmas[k]);
      }
    }
    if (drift_on && i > first) {
      for (int k = 0; k < 6; ++k) {
        drift[k] = drift_phi * drift[k] + drift_innovation * drift_rng.Gaussian(drift_sigmas[k]);
      }
    }
    p += Eigen::Vector3d(noise[0] + drift[0], noise[1] + drift[1], noise[2] + drift[2]);
    NavRecord r;
    r.time_gps_sow = sow;
    r.position = frame.GeodeticFromLocal(p);
    const Eigen::Matrix3d nav_from_local =
        frame.LocalFromNavRotation(r.position.latitude_rad, r.position.longitude_rad).transpose();
    const Eigen::Vector3d rph = RollPitchYawFromRotation(nav_from_local * pose.local_from_body);
    if (t >= 0.0 && t <= duration_s) {
      for (int k = 0; k < 3; ++k) attitude_error_sum[k] += noise[3 + k] + drift[3 + k];
      ++attitude_error_count;
    }
    r.roll_rad = rph[0] + noise[3] + drift[3];
    r.pitch_rad = rph[1] + noise[4] + drift[4];
    r.heading_rad = WrapAngleRad(rph[2] + noise[5] + drift[5]);
    r.wander_rad = 0.0;
    r.velocity_ned_mps = nav_from_local * pose.velocity_local_mps;
    r.acceleration_body_mps2 = pose.local_from_body.transpose() * pose.acceleration_local_mps2;
    r.angular_rate_body_radps = pose.angular_rate_body_radps;
    records.push_back(r);
  }
  if (attitude_error_count > 0) {
    const double n = static_cast<double>(attitude_error_count);
    summary.mean_ins_roll_error_deg = RadToDeg(attitude_error_sum[0] / n);
    summary.mean_ins_pitch_error_deg = RadToDeg(attitude_error_sum[1] / n);
    summary.mean_ins_heading_error_deg = RadToDeg(attitude_error_sum[2] / n);
  }
  WriteSbet(summary.sbet_path, records);
  summary.sbet_records = records.size();
  summary.sbet_bytes = static_cast<std::uint64_t>(fs::file_size(summary.sbet_path, ec));

  // ---- Manifest and truth ----------------------------------------------------------------
  Report(progress, "writing flight.yaml and truth.yaml", 0.98);
  FlightManifest manifest;
  manifest.name = options.scenario;
  manifest.manifest_path = fs::absolute(summary.manifest_path).string();
  manifest.lidar.path = fs::absolute(summary.pcap_path).string();
  manifest.lidar.format = "velodyne-pcap";
  manifest.lidar.model = "VLP-16";
  manifest.lidar.return_mode = "strongest";
  manifest.trajectory.path = fs::absolute(summary.sbet_path).string();
  manifest.trajectory.format = "sbet";
  // The simulated INS's slow position error, as a post-processing report would state it: 0
  // for white noise alone.
  const double slow_sigma_m =
      std::max({options.ins_drift_sigma_horizontal_m, options.ins_drift_sigma_vertical_m,
                options.line_bias_sigma_m,
                options.ins_correlation_time_s > 0
                    ? std::max(options.ins_sigma_horizontal_m, options.ins_sigma_vertical_m)
                    : 0.0});
  manifest.trajectory.position_error_sigma_m = slow_sigma_m;
  if (slow_sigma_m > 0) {
    manifest.trajectory.position_error_correlation_time_s =
        options.ins_drift_sigma_horizontal_m > 0 || options.ins_drift_sigma_vertical_m > 0
            ? options.ins_drift_correlation_time_s
        : options.ins_correlation_time_s > 0 ? options.ins_correlation_time_s
                                             : 1e6;  // a bias per line: constant
  }
  manifest.leap_seconds = options.leap_seconds;
  manifest.lidar_time_offset_s = 0.0;  // the user does not know the LiDAR clock's offset
  manifest.initial_body_from_lidar = options.initial_body_from_lidar;
  SaveFlightManifest(manifest, summary.manifest_path);
  const auto wall_end = std::chrono::steady_clock::now();
  summary.wall_time_s = std::chrono::duration<double>(wall_end - wall_start).count();
  WriteFileAtomically(summary.truth_path, TruthYaml(options, path, base, summary, bias));
  Report(progress, "done", 1.0);
  return summary;
}

}  // namespace boresight

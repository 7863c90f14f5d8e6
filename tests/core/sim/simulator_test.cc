#include "core/sim/simulator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/flight/flight.h"
#include "core/flight/flight_manifest.h"
#include "core/geometry/geodesy.h"
#include "core/lidar/lidar_reader.h"
#include "core/lidar/nmea.h"
#include "core/lidar/velodyne_packet.h"
#include "core/nav/sbet.h"
#include "core/nav/trajectory.h"
#include "core/sim/ray_caster.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;

// A short "demo" flight: the first line and the start of the first turn.
SimulationOptions SmallFlight(std::uint64_t seed = 1) {
  SimulationOptions options = ScenarioOptions("demo");
  options.seed = seed;
  options.scale = 0.25;
  options.max_duration_s = 4.0;
  return options;
}

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::current_path() / name;
  fs::remove_all(dir);
  return dir.string();
}

double Rms(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}
double Percentile(std::vector<double> v, double q) {
  for (double& x : v) x = std::abs(x);
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

// One small flight shared by the read-back tests.
class SimulatedFlightTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    options_ = new SimulationOptions(SmallFlight());
    dir_ = new std::string(FreshDir("small_flight"));
    summary_ = new SimulationSummary(SimulateFlight(*options_, *dir_));
  }
  static void TearDownTestSuite() {
    delete options_;
    delete dir_;
    delete summary_;
  }
  static SimulationOptions* options_;
  static std::string* dir_;
  static SimulationSummary* summary_;
};
SimulationOptions* SimulatedFlightTest::options_ = nullptr;
std::string* SimulatedFlightTest::dir_ = nullptr;
SimulationSummary* SimulatedFlightTest::summary_ = nullptr;

TEST_F(SimulatedFlightTest, WritesTheFourFiles) {
  for (const char* name : {"lidar.pcap", "trajectory.out", "flight.yaml", "truth.yaml"}) {
    EXPECT_TRUE(fs::exists(fs::path(*dir_) / name)) << name;
  }
  EXPECT_EQ(summary_->pcap_bytes, fs::file_size(summary_->pcap_path));
  EXPECT_GT(summary_->points, summary_->firings / 4);
  EXPECT_LT(summary_->points, summary_->firings);
  std::cout << summary_->BriefReport() << "\n";
}

TEST_F(SimulatedFlightTest, ManifestLoadsAndCarriesTheInitialGuess) {
  const FlightManifest manifest = LoadFlightManifest(summary_->manifest_path);
  EXPECT_EQ(fs::path(manifest.lidar.path), fs::absolute(summary_->pcap_path));
  EXPECT_EQ(fs::path(manifest.trajectory.path), fs::absolute(summary_->sbet_path));
  EXPECT_EQ(manifest.lidar.model, "VLP-16");
  EXPECT_EQ(manifest.trajectory.format, "sbet");
  for (int i = 0; i < 6; ++i) {
    EXPECT_DOUBLE_EQ(manifest.initial_body_from_lidar[i], options_->initial_body_from_lidar[i]);
  }
  // Paths are written relative to the manifest.
  EXPECT_THAT(ReadWholeFile(summary_->manifest_path), ::testing::HasSubstr("path: lidar.pcap"));
}

TEST_F(SimulatedFlightTest, TruthYamlHasTheTruthAndEveryKnob) {
  const std::string truth = ReadWholeFile(summary_->truth_path);
  EXPECT_THAT(truth, ::testing::HasSubstr("body_from_lidar: {roll_deg: 88.8"));
  for (const SimulationKnob& knob : SimulationKnobs(*options_)) {
    EXPECT_THAT(truth, ::testing::HasSubstr(knob.name + ": ")) << knob.name;
  }
}

TEST_F(SimulatedFlightTest, TruthYamlReadsBackAndReproducesTheRun) {
  const SimulationTruth truth = ReadSimulationTruth(summary_->truth_path);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(truth.body_from_lidar[i], options_->truth_body_from_lidar[i]);
    EXPECT_EQ(truth.initial_body_from_lidar[i], options_->initial_body_from_lidar[i]);
  }
  const auto a = SimulationKnobs(*options_), b = SimulationKnobs(truth.options);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].value, b[i].value) << a[i].name;
  EXPECT_EQ(truth.start_gps_sow, TimeBase(*options_).start_gps_sow);
  // A shortened copy of the run made from truth.yaml alone matches the original's start.
  SimulationOptions again = truth.options;
  again.max_duration_s = 0.2;
  SimulationOptions original = *options_;
  original.max_duration_s = 0.2;
  EXPECT_EQ(Sha256OfFile(SimulateFlight(again, FreshDir("from_truth")).pcap_path),
            Sha256OfFile(SimulateFlight(original, FreshDir("from_options")).pcap_path));
  // Bad truth files name the file and the key.
  const std::string bad = (fs::current_path() / "bad_truth.yaml").string();
  WriteFileAtomically(bad, "body_from_lidar: {roll_deg: 1}\n");
  try {
    ReadSimulationTruth(bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("bad_truth.yaml"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("body_from_lidar.pitch_deg"));
  }
  std::string text = ReadWholeFile(summary_->truth_path);
  text.replace(text.find("  seed: 1\n"), 10, "  seed: 1\n  bogus_knob: 3\n");
  WriteFileAtomically(bad, text);
  EXPECT_THROW(ReadSimulationTruth(bad), Error);
}

TEST(SimulatorTest, FlightAcrossTheTopOfTheHourKeepsContinuousTimes) {
  SimulationOptions options = SmallFlight();
  options.start_utc = "2026-06-15T10:59:59Z";
  options.max_duration_s = 2.0;
  const SimulationSummary summary = SimulateFlight(options, FreshDir("top_of_hour"));
  const SimulationTimeBase base = TimeBase(options);
  auto reader = OpenLidarReader(summary.pcap_path, LidarReaderOptions{});
  LidarPoints batch;
  double previous = -1.0, first = -1.0, last = -1.0;
  while (reader->ReadBatch(&batch)) {
    for (const LidarPoint& point : batch) {
      if (first < 0) first = point.time_gps_sow;
      // Half of each rotation looks at the sky; a wrap of the hour would jump by 3600 s.
      if (previous >= 0) {
        ASSERT_LT(std::abs(point.time_gps_sow - previous), 0.1);
      }
      previous = last = point.time_gps_sow;
    }
  }
  EXPECT_NEAR(first, base.start_gps_sow, 0.01);
  EXPECT_NEAR(last, base.start_gps_sow + 2.0, 0.01);
}

// Walks the pcap by hand (independently of the project's reader).
TEST_F(SimulatedFlightTest, PacketsHaveTheVlp16StructureAndRates) {
  const std::string bytes = ReadWholeFile(summary_->pcap_path);
  const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data());
  ASSERT_GE(bytes.size(), 24u);
  EXPECT_EQ(ReadU32Le(p), 0xa1b2c3d4u);
  EXPECT_EQ(ReadU32Le(p + 20), 1u);  // Ethernet
  std::map<std::uint32_t, int> data_per_second, position_per_second;
  size_t offset = 24;
  int data = 0, position = 0;
  std::uint32_t previous_stamp = 0;
  const SimulationTimeBase base = TimeBase(*options_);
  while (offset + 16 <= bytes.size()) {
    const std::uint32_t ts = ReadU32Le(p + offset);
    const std::uint32_t incl = ReadU32Le(p + offset + 8);
    const std::uint8_t* frame = p + offset + 16;
    ASSERT_LE(offset + 16 + incl, bytes.size());
    const int port = (frame[36] << 8) | frame[37];
    const std::uint8_t* payload = frame + 42;
    const size_t payload_size = incl - 42;
    if (port == kVelodyneDataPort) {
      ASSERT_EQ(payload_size, kVelodyneDataPacketBytes);
      EXPECT_EQ(payload[1204], 0x37);
      EXPECT_EQ(payload[1205], 0x22);
      for (int b = 0; b < 12; ++b) {
        ASSERT_EQ(payload[100 * b], 0xFF);
        ASSERT_EQ(payload[100 * b + 1], 0xEE);
        ASSERT_LT(ReadU16Le(payload + 100 * b + 2), 36000);
      }
      const std::uint32_t stamp = ReadU32Le(payload + 1200);
      if (data > 0) {
        EXPECT_NEAR(static_cast<double>(stamp - previous_stamp), 1327.1, 1.0);
      }
      previous_stamp = stamp;
      ++data_per_second[ts];
      ++data;
    } else if (port == kVelodynePositionPort) {
      ASSERT_EQ(payload_size, kVelodynePositionPacketBytes);
      EXPECT_EQ(payload[kPositionPpsOffset], 2);  // PPS locked
      const std::string nmea(reinterpret_cast<const char*>(payload + kPositionNmeaOffset));
      GprmcFix fix;
      std::string problem;
      ASSERT_TRUE(ParseGprmc(nmea, &fix, &problem)) << problem << ": " << nmea;
      EXPECT_TRUE(fix.valid);
      EXPECT_NEAR(fix.latitude_deg, options_->latitude_deg, 0.01);
      EXPECT_NEAR(fix.longitude_deg, options_->longitude_deg, 0.01);
      // The fix is the last whole UTC second before the packet's capture time.
      EXPECT_NEAR(fix.UnixSeconds(), std::floor(ts), 1.0);
      EXPECT_GE(fix.UnixSeconds(), static_cast<double>(base.start_unix_s));
      ++position_per_second[ts];
      ++position;
    }
    offset += 16 + incl;
  }
  EXPECT_EQ(offset, bytes.size());
  EXPECT_EQ(static_cast<std::uint64_t>(data), summary_->data_packets);
  EXPECT_EQ(static_cast<std::uint64_t>(position), summary_->position_packets);
  // Whole seconds (not the first or last, which are partial).
  ASSERT_GE(data_per_second.size(), 3u);
  for (auto it = std::next(data_per_second.begin()); it != std::prev(data_per_second.end()); ++it) {
    EXPECT_NEAR(it->second, 753.5, 1.0) << "second " << it->first;
    EXPECT_NEAR(position_per_second[it->first], 147, 1) << "second " << it->first;
  }
}

struct Residuals {
  std::vector<double> along_ray_m;       // measured range - true range along the ray
  std::vector<double> to_surface_m;      // distance to the plane of the true surface hit
  std::vector<double> to_surface_ins_m;  // same, georeferenced with the noisy SBET
  size_t misses = 0;                     // decoded rays that found no surface
  size_t per_kind[5] = {};               // points per true surface kind
  size_t points = 0;
};

Residuals ComputeResiduals(const SimulationOptions& options, const SimulationSummary& summary) {
  const Scene scene = BuildScene(options);
  const RayCaster caster(scene);
  const FlightPath path = BuildFlightPath(options);
  const SimulationTimeBase base = TimeBase(options);
  const LocalTangentFrame frame(Geodetic{DegToRad(options.latitude_deg),
                                         DegToRad(options.longitude_deg), options.ground_height_m});
  const Trajectory trajectory(ReadSbet(summary.sbet_path), summary.sbet_path, frame);
  const Rigid3d body_from_lidar = options.truth_body_from_lidar.ToBodyFromLidar();
  auto reader = OpenLidarReader(summary.pcap_path, LidarReaderOptions{});
  Residuals r;
  LidarPoints batch;
  while (reader->ReadBatch(&batch)) {
    for (const LidarPoint& point : batch) {
      ++r.points;
      const double t = point.time_gps_sow - base.start_gps_sow;
      Eigen::Vector3d position;
      Eigen::Matrix3d local_from_body;
      path.EvaluatePose(t, &position, &local_from_body);
      const Rigid3d local_from_lidar = Rigid3d{local_from_body, position} * body_from_lidar;
      const Eigen::Vector3d p_lidar = point.point_in_lidar_m.cast<double>();
      const Eigen::Vector3d p_local = local_from_lidar * p_lidar;
      const Eigen::Vector3d origin = local_from_lidar.translation;
      const double range = (p_local - origin).norm();
      RayHit hit;
      if (!caster.Cast(origin, (p_local - origin) / range, 0.1, 130.0, &hit)) {
        ++r.misses;
        continue;
      }
      const double along = range - hit.range_m;
      if (std::abs(along) > 0.2) {  // the decoded ray grazed an edge and found another surface
        ++r.misses;
        continue;
      }
      ++r.per_kind[static_cast<int>(scene.info(hit.triangle).kind)];
      r.along_ray_m.push_back(along);
      r.to_surface_m.push_back(scene.DistanceToPlane(hit.triangle, p_local));
      const Eigen::Vector3d p_ins =
          trajectory.LocalFromBodyAt(point.time_gps_sow) * (body_from_lidar * p_lidar);
      r.to_surface_ins_m.push_back(scene.DistanceToPlane(hit.triangle, p_ins));
    }
  }
  return r;
}

TEST_F(SimulatedFlightTest, PointsReadBackLieOnTheSceneWithinTheRangeNoise) {
  const Residuals r = ComputeResiduals(*options_, *summary_);
  ASSERT_EQ(r.points, summary_->points);
  ASSERT_GT(r.along_ray_m.size(), 100000u);
  const double sigma = options_->range_noise_m;
  const double rms = Rms(r.along_ray_m);
  const double p99 = Percentile(r.along_ray_m, 0.99);
  const double surface_rms = Rms(r.to_surface_m);
  const double ins_rms = Rms(r.to_surface_ins_m);
  std::cout << "points " << r.points << ", edge misses " << r.misses << "; along-ray RMS "
            << rms * 1000 << " mm (sigma " << sigma * 1000 << " mm), p99 " << p99 * 1000
            << " mm; point-to-surface RMS " << surface_rms * 1000 << " mm; with the noisy SBET "
            << ins_rms * 1000 << " mm\n";
  EXPECT_LT(static_cast<double>(r.misses), 0.005 * r.points);
  // The urban scene is seen as ground, facades, roofs and vegetation.
  const double n = static_cast<double>(r.along_ray_m.size());
  EXPECT_GT(r.per_kind[static_cast<int>(SurfaceKind::kGround)], 0.3 * n);
  EXPECT_GT(r.per_kind[static_cast<int>(SurfaceKind::kWall)], 0.01 * n);
  EXPECT_GT(r.per_kind[static_cast<int>(SurfaceKind::kRoof)], 0.01 * n);
  EXPECT_GT(r.per_kind[static_cast<int>(SurfaceKind::kVegetation)], 0.001 * n);
  EXPECT_NEAR(rms, sigma, 0.1 * sigma);
  EXPECT_LT(p99, 4.0 * sigma);
  EXPECT_LT(surface_rms, 1.05 * sigma);
  // The INS noise (2 cm / 3 cm position, 0.005-0.01 deg attitude) makes the cloud blurrier,
  // but not by more than its own size.
  EXPECT_GT(ins_rms, 1.2 * surface_rms);
  EXPECT_LT(ins_rms, std::sqrt(sigma * sigma + 0.03 * 0.03 + 0.02 * 0.02) * 1.5);
}

TEST_F(SimulatedFlightTest, LoadFlightGivesEveryPointOnTheTrajectoryTimeBase) {
  const Flight flight = LoadFlight(summary_->manifest_path, LoadFlightOptions{});
  EXPECT_EQ(flight.stats.points_read, summary_->points);
  EXPECT_EQ(flight.points.size(), summary_->points);
  EXPECT_EQ(flight.stats.points_before_trajectory + flight.stats.points_after_trajectory, 0u);
  // Georeferenced with the loaded (noisy) trajectory and the truth, the points lie on the
  // scene within range + INS noise. The loader's local frame has its own origin: compare in
  // ECEF through both frames.
  const Scene scene = BuildScene(*options_);
  const RayCaster caster(scene);
  const LocalTangentFrame frame(Geodetic{DegToRad(options_->latitude_deg),
                                         DegToRad(options_->longitude_deg),
                                         options_->ground_height_m});
  const Rigid3d body_from_lidar = options_->truth_body_from_lidar.ToBodyFromLidar();
  std::vector<double> heights;
  size_t ground = 0;
  for (size_t i = 0; i < flight.points.size(); i += 50) {
    const LidarPoint& point = flight.points[i];
    const Eigen::Vector3d p = frame.LocalFromEcef(flight.trajectory.frame().EcefFromLocal(
        flight.trajectory.LocalFromBodyAt(point.time_gps_sow) *
        (body_from_lidar * point.point_in_lidar_m.cast<double>())));
    // Points well away from buildings and trees: straight down to the ground.
    RayHit hit;
    if (!caster.Cast(p + Eigen::Vector3d(0, 0, 30), -Eigen::Vector3d::UnitZ(), 0.0, 60.0, &hit)) {
      continue;
    }
    if (scene.info(hit.triangle).kind != SurfaceKind::kGround) continue;
    if (std::abs(p.z()) > 0.5) continue;  // on a low facade or pole
    heights.push_back(p.z());
    ++ground;
  }
  ASSERT_GT(ground, 2000u);
  const double rms = Rms(heights);
  EXPECT_GT(rms, 0.01);
  EXPECT_LT(rms, 0.045);
}

TEST_F(SimulatedFlightTest, SbetSamplesTheMotionAtItsRate) {
  const std::vector<NavRecord> records = ReadSbet(summary_->sbet_path);
  const SimulationTimeBase base = TimeBase(*options_);
  ASSERT_EQ(records.size(), summary_->sbet_records);
  EXPECT_LE(records.front().time_gps_sow, base.start_gps_sow - 0.99);
  EXPECT_GE(records.back().time_gps_sow, base.start_gps_sow + summary_->flight_duration_s + 0.99);
  for (size_t i = 1; i < records.size(); ++i) {
    ASSERT_NEAR(records[i].time_gps_sow - records[i - 1].time_gps_sow, 1.0 / 200.0, 1e-9);
  }
}

TEST(SimulatorTest, NoiseFreeSbetIsConsistentWithTheMotion) {
  SimulationOptions options = SmallFlight();
  options.max_duration_s = 4.0;
  options.ins_sigma_horizontal_m = options.ins_sigma_vertical_m = 0.0;
  options.ins_sigma_roll_pitch_deg = options.ins_sigma_heading_deg = 0.0;
  options.sbet_rate_hz = 100.0;
  const SimulationSummary summary = SimulateFlight(options, FreshDir("noise_free"));
  const std::vector<NavRecord> records = ReadSbet(summary.sbet_path);
  ASSERT_GT(records.size(), 250u);
  const LocalTangentFrame frame(Geodetic{DegToRad(options.latitude_deg),
                                         DegToRad(options.longitude_deg), options.ground_height_m});
  const double line_end_sow =
      TimeBase(options).start_gps_sow + BuildFlightPath(options).line_intervals()[0].end_s;
  // In the first turn: angular rates and accelerations are the derivatives of the attitude and
  // the velocity (checked where the turn rate is steady).
  int turn_records = 0;
  for (size_t i = 1; i + 1 < records.size(); ++i) {
    const NavRecord& r = records[i];
    if (r.time_gps_sow < line_end_sow + 0.1 ||
        (records[i + 1].angular_rate_body_radps - records[i - 1].angular_rate_body_radps).norm() >
            1e-9 ||
        r.angular_rate_body_radps.norm() < 0.1) {
      continue;
    }
    ++turn_records;
    const double dt = records[i + 1].time_gps_sow - records[i - 1].time_gps_sow;
    auto local_from_body = [&](const NavRecord& n) -> Eigen::Matrix3d {
      return frame.LocalFromNavRotation(n.position.latitude_rad, n.position.longitude_rad) *
             NavFromBodyRotation(n.roll_rad, n.pitch_rad, n.heading_rad);
    };
    const Eigen::AngleAxisd delta(local_from_body(records[i - 1]).transpose() *
                                  local_from_body(records[i + 1]));
    EXPECT_LT((delta.axis() * delta.angle() / dt - r.angular_rate_body_radps).norm(), 1e-4);
    const Eigen::Vector3d accel_nav =
        (records[i + 1].velocity_ned_mps - records[i - 1].velocity_ned_mps) / dt;
    const Eigen::Matrix3d nav_from_body =
        NavFromBodyRotation(r.roll_rad, r.pitch_rad, r.heading_rad);
    EXPECT_LT((nav_from_body * r.acceleration_body_mps2 - accel_nav).norm(), 0.02);
  }
  EXPECT_GT(turn_records, 50);
  for (size_t i = 1; i + 1 < records.size(); ++i) {
    const NavRecord& r = records[i];
    if (records[i + 1].time_gps_sow > line_end_sow) break;  // the first turn begins
    const Eigen::Vector3d before = frame.LocalFromGeodetic(records[i - 1].position);
    const Eigen::Vector3d after = frame.LocalFromGeodetic(records[i + 1].position);
    const Eigen::Vector3d velocity_local =
        (after - before) / (records[i + 1].time_gps_sow - records[i - 1].time_gps_sow);
    const Eigen::Matrix3d local_from_nav =
        frame.LocalFromNavRotation(r.position.latitude_rad, r.position.longitude_rad);
    EXPECT_LT((local_from_nav * r.velocity_ned_mps - velocity_local).norm(), 1e-3);
    // On the first line: heading = direction of travel, the UAV's roll and pitch.
    EXPECT_NEAR(r.heading_rad, std::atan2(r.velocity_ned_mps.y(), r.velocity_ned_mps.x()),
                DegToRad(0.001));
    EXPECT_NEAR(r.pitch_rad, DegToRad(options.path.pitch_deg), DegToRad(0.001));
    EXPECT_NEAR(r.roll_rad, 0.0, DegToRad(0.001));
    EXPECT_NEAR(r.position.height_m - options.ground_height_m, options.height_m, 0.01);
  }
}

TEST(SimulatorTest, ThesisPassSeesAllThreePlanes) {
  SimulationOptions options = ScenarioOptions("thesis");
  options.scale = 0.5;  // the first line, 60 m across the corner, 12 s
  options.max_duration_s = 12.0;
  const SimulationSummary summary = SimulateFlight(options, FreshDir("thesis_pass"));
  const Residuals r = ComputeResiduals(options, summary);
  std::cout << "thesis pass: " << r.points << " points, ground " << r.per_kind[0] << ", walls "
            << r.per_kind[1] << "\n";
  EXPECT_GT(r.per_kind[static_cast<int>(SurfaceKind::kGround)], 10000u);
  EXPECT_GT(r.per_kind[static_cast<int>(SurfaceKind::kWall)], 10000u);
  EXPECT_NEAR(Rms(r.along_ray_m), options.range_noise_m, 0.1 * options.range_noise_m);
  EXPECT_LT(Percentile(r.along_ray_m, 0.99), 4.0 * options.range_noise_m);
  // Both walls: the planes x = 0 and y = 0.
  const Scene scene = BuildScene(options);
  const FlightPath path = BuildFlightPath(options);
  const Rigid3d body_from_lidar = options.truth_body_from_lidar.ToBodyFromLidar();
  const SimulationTimeBase base = TimeBase(options);
  size_t on_x0 = 0, on_y0 = 0;
  auto reader = OpenLidarReader(summary.pcap_path, LidarReaderOptions{});
  LidarPoints batch;
  while (reader->ReadBatch(&batch)) {
    for (const LidarPoint& point : batch) {
      Eigen::Vector3d position;
      Eigen::Matrix3d local_from_body;
      path.EvaluatePose(point.time_gps_sow - base.start_gps_sow, &position, &local_from_body);
      const Eigen::Vector3d p = Rigid3d{local_from_body, position} *
                                (body_from_lidar * point.point_in_lidar_m.cast<double>());
      if (p.z() > 0.5 && std::abs(p.x()) < 0.1) ++on_x0;
      if (p.z() > 0.5 && std::abs(p.y()) < 0.1) ++on_y0;
    }
  }
  EXPECT_GT(on_x0, 3000u);
  EXPECT_GT(on_y0, 3000u);
}

TEST(SimulatorTest, InsNoiseHasItsSigmaWhiteOrCorrelated) {
  for (const double tau_s : {0.0, 0.2}) {
    SimulationOptions options = SmallFlight(3);
    options.max_duration_s = 2.0;
    options.ins_correlation_time_s = tau_s;
    options.sbet_rate_hz = 1000.0;
    options.ins_sigma_vertical_m = 0.03;
    const SimulationSummary summary = SimulateFlight(options, FreshDir("ins_noise"));
    const std::vector<NavRecord> records = ReadSbet(summary.sbet_path);
    const double true_height = options.ground_height_m + options.height_m;
    std::vector<double> error, step;
    for (size_t i = 0; i < records.size(); ++i) {
      // The first line (and its extension before the start) is flown at one height; the
      // curvature of the local frame adds well under a millimetre here.
      if (records[i].time_gps_sow > TimeBase(options).start_gps_sow + 2.0) break;
      error.push_back(records[i].position.height_m - true_height);
      if (i > 0) step.push_back(error.back() - error[error.size() - 2]);
    }
    ASSERT_GT(error.size(), 2500u);
    const double rms = Rms(error), step_rms = Rms(step);
    std::cout << "tau " << tau_s << " s: height error RMS " << rms * 1000 << " mm, step RMS "
              << step_rms * 1000 << " mm\n";
    if (tau_s == 0.0) {
      EXPECT_NEAR(rms, 0.03, 0.003);
      EXPECT_NEAR(step_rms, 0.03 * std::sqrt(2.0), 0.005);  // independent samples
    } else {
      EXPECT_NEAR(rms, 0.03, 0.01);  // 3 s of a 0.2 s process: a loose check
      // sqrt(2 (1 - phi)) sigma per 1 ms step: about 3 mm.
      EXPECT_LT(step_rms, 0.005);
    }
  }
}

// The summary's mean INS attitude error is the mean of what the SBET's roll, pitch and heading
// differ by from an error-free run of the same flight, over the flight's records.
TEST(SimulatorTest, MeanInsAttitudeErrorIsTheSbetsMeanError) {
  SimulationOptions options = SmallFlight(5);
  options.max_duration_s = 3.0;
  options.ins_sigma_horizontal_m = options.ins_sigma_vertical_m = 0.0;
  options.ins_sigma_roll_pitch_deg = options.ins_sigma_heading_deg = 0.0;
  const SimulationSummary clean = SimulateFlight(options, FreshDir("attitude_clean"));
  options.ins_sigma_roll_pitch_deg = 0.005;  // white
  options.ins_drift_sigma_heading_deg = 0.01;
  const SimulationSummary noisy = SimulateFlight(options, FreshDir("attitude_noisy"));
  const std::vector<NavRecord> a = ReadSbet(clean.sbet_path), b = ReadSbet(noisy.sbet_path);
  ASSERT_EQ(a.size(), b.size());
  const double start = TimeBase(options).start_gps_sow;
  double sum[3] = {0, 0, 0};
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double t = a[i].time_gps_sow - start;
    if (t < 0 || t > noisy.flight_duration_s) continue;
    sum[0] += b[i].roll_rad - a[i].roll_rad;
    sum[1] += b[i].pitch_rad - a[i].pitch_rad;
    sum[2] += WrapAngleRad(b[i].heading_rad - a[i].heading_rad);
    ++n;
  }
  ASSERT_GT(n, 100);
  EXPECT_NEAR(noisy.mean_ins_roll_error_deg, RadToDeg(sum[0] / n), 1e-9);
  EXPECT_NEAR(noisy.mean_ins_pitch_error_deg, RadToDeg(sum[1] / n), 1e-9);
  EXPECT_NEAR(noisy.mean_ins_heading_error_deg, RadToDeg(sum[2] / n), 1e-9);
  EXPECT_GT(std::abs(noisy.mean_ins_heading_error_deg), 1e-4);  // a wander, not averaged away
  EXPECT_EQ(clean.mean_ins_roll_error_deg, 0.0);
  EXPECT_EQ(clean.mean_ins_heading_error_deg, 0.0);
}

TEST(SimulatorTest, LineBiasIsConstantOnEachLine) {
  SimulationOptions options = SmallFlight(4);
  options.max_duration_s = 8.0;  // lines 0 and 1 and the turn between them
  options.ins_sigma_horizontal_m = options.ins_sigma_vertical_m = 0.0;
  options.ins_sigma_roll_pitch_deg = options.ins_sigma_heading_deg = 0.0;
  options.line_bias_sigma_m = 0.1;
  options.sbet_rate_hz = 50.0;
  const SimulationSummary summary = SimulateFlight(options, FreshDir("line_bias"));
  const FlightPath path = BuildFlightPath(options);
  const SimulationTimeBase base = TimeBase(options);
  const LocalTangentFrame frame(Geodetic{DegToRad(options.latitude_deg),
                                         DegToRad(options.longitude_deg), options.ground_height_m});
  Eigen::Vector3d bias[2];
  for (int line = 0; line < 2; ++line) {
    const LineInterval& interval = path.line_intervals()[line];
    std::vector<Eigen::Vector3d> offsets;
    for (const NavRecord& r : ReadSbet(summary.sbet_path)) {
      const double t = r.time_gps_sow - base.start_gps_sow;
      if (t < interval.start_s || t > interval.end_s) continue;
      offsets.push_back(frame.LocalFromGeodetic(r.position) - path.Evaluate(t).position_local_m);
    }
    ASSERT_GT(offsets.size(), 50u);
    for (const auto& o : offsets) EXPECT_LT((o - offsets.front()).norm(), 1e-6);
    bias[line] = offsets.front();
    EXPECT_GT(bias[line].norm(), 0.01);
    EXPECT_LT(bias[line].norm(), 0.6);
  }
  EXPECT_GT((bias[0] - bias[1]).norm(), 0.01);
}

TEST(SimulatorTest, SameSeedGivesIdenticalFilesOtherSeedDifferent) {
  SimulationOptions options = SmallFlight(7);
  options.max_duration_s = 0.6;
  const SimulationSummary a = SimulateFlight(options, FreshDir("seed7a"));
  const SimulationSummary b = SimulateFlight(options, FreshDir("seed7b"));
  options.seed = 8;
  const SimulationSummary c = SimulateFlight(options, FreshDir("seed8"));
  EXPECT_EQ(Sha256OfFile(a.pcap_path), Sha256OfFile(b.pcap_path));
  EXPECT_EQ(Sha256OfFile(a.sbet_path), Sha256OfFile(b.sbet_path));
  EXPECT_EQ(Sha256OfFile(a.manifest_path), Sha256OfFile(b.manifest_path));
  EXPECT_EQ(Sha256OfFile(a.truth_path), Sha256OfFile(b.truth_path));
  EXPECT_NE(Sha256OfFile(a.pcap_path), Sha256OfFile(c.pcap_path));
  EXPECT_NE(Sha256OfFile(a.sbet_path), Sha256OfFile(c.sbet_path));
  EXPECT_NE(Sha256OfFile(a.truth_path), Sha256OfFile(c.truth_path));
}

TEST(SimulatorTest, ClockOffsetShiftsTheLidarTimestamps) {
  SimulationOptions options = SmallFlight();
  options.max_duration_s = 0.3;
  const SimulationSummary plain = SimulateFlight(options, FreshDir("clock0"));
  options.clock_offset_s = 0.001;
  const SimulationSummary shifted = SimulateFlight(options, FreshDir("clock1"));
  auto first_point_time = [](const std::string& pcap) {
    auto reader = OpenLidarReader(pcap, LidarReaderOptions{});
    LidarPoints batch;
    EXPECT_TRUE(reader->ReadBatch(&batch));
    return batch.front().time_gps_sow;
  };
  EXPECT_NEAR(first_point_time(shifted.pcap_path) - first_point_time(plain.pcap_path), 0.001, 2e-6);
  EXPECT_THAT(ReadWholeFile(shifted.truth_path),
              ::testing::HasSubstr("correct_lidar_time_offset_s: -0.001"));
  // The SBET is on GPS time and does not move.
  EXPECT_EQ(Sha256OfFile(plain.sbet_path), Sha256OfFile(shifted.sbet_path));
}

TEST(SimulatorTest, KnobsRoundTripAndUnknownKeysListTheKnownOnes) {
  const SimulationOptions recommended = ScenarioOptions("recommended");
  SimulationOptions copy = ScenarioOptions("thesis");
  for (const SimulationKnob& knob : SimulationKnobs(recommended)) {
    SetSimulationKnob(knob.name, knob.value, &copy);
  }
  const auto a = SimulationKnobs(recommended), b = SimulationKnobs(copy);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].value, b[i].value) << a[i].name;
  try {
    SetSimulationKnob("range_noise", "0.02", &copy);
    FAIL() << "unknown knob accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("range_noise_m"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("sbet_rate_hz"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("clock_offset_s"));
  }
  EXPECT_THROW(SetSimulationKnob("range_noise_m", "abc", &copy), Error);
  EXPECT_THROW(SetSimulationKnob("seed", "-3", &copy), Error);
  SetSimulationKnob("range_noise_m", "0.02", &copy);
  EXPECT_DOUBLE_EQ(copy.range_noise_m, 0.02);
  SetSimulationKnob("start_utc", "2026-13-01T00:00:00Z", &copy);
  EXPECT_THROW(copy.Check(), Error);
}

TEST(SimulatorTest, ScenariosAreValidAndUnknownOnesAreNamed) {
  for (const std::string& name : ScenarioNames()) {
    EXPECT_NO_THROW(ScenarioOptions(name).Check()) << name;
  }
  try {
    ScenarioOptions("nope");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("thesis-two-heights"));
  }
  const SimulationOptions thesis = ScenarioOptions("thesis");
  EXPECT_DOUBLE_EQ(thesis.truth_body_from_lidar.pitch_deg, 77.0);
  EXPECT_DOUBLE_EQ(thesis.initial_body_from_lidar.z_m, 0.36);
  EXPECT_EQ(thesis.scene, "planes3");
  // The start time: GPS week and seconds of week agree with the UTC date.
  const SimulationTimeBase base = TimeBase(thesis);
  EXPECT_NEAR(base.gps_week * kSecondsPerWeek + base.start_gps_sow,
              base.start_unix_s - kUnixToGpsEpochS + 18.0, 1e-6);
  EXPECT_NEAR(GpsSecondsOfWeekFromUnix(static_cast<double>(base.start_unix_s), 18),
              base.start_gps_sow, 1e-6);
}

// survey-10min is realistic three times as long over a block three times as wide, with every
// line and its turns (a turn radius beyond the ends) over the block, as scale 3 alone is not.
TEST(SimulatorTest, TheTenMinuteSurveyFliesOverItsBlock) {
  const SimulationOptions survey = ScenarioOptions("survey-10min");
  const SimulationOptions realistic = ScenarioOptions("realistic");
  EXPECT_DOUBLE_EQ(survey.scale, 3.0);
  EXPECT_DOUBLE_EQ(survey.urban.size_m, 3.0 * realistic.urban.size_m);
  EXPECT_EQ(survey.urban.building_count, 9 * realistic.urban.building_count);
  EXPECT_DOUBLE_EQ(survey.clock_offset_s, realistic.clock_offset_s);
  EXPECT_DOUBLE_EQ(survey.ins_drift_sigma_heading_deg, realistic.ins_drift_sigma_heading_deg);
  EXPECT_EQ(survey.truth_body_from_lidar.roll_deg, realistic.truth_body_from_lidar.roll_deg);
  auto reach_m = [](const SimulationOptions& o) {
    double reach = 0.0;
    for (const FlightLineSpec& line : BuildFlightLines(o)) {
      reach = std::max(
          {reach, line.start_en_m.cwiseAbs().maxCoeff(), line.end_en_m.cwiseAbs().maxCoeff()});
    }
    return reach + o.path.turn_radius_m;
  };
  EXPECT_LT(reach_m(survey), 0.5 * survey.urban.size_m);
  SimulationOptions scaled = realistic;
  scaled.scale = 3.0;
  EXPECT_GT(reach_m(scaled), 0.5 * scaled.urban.size_m);  // what the scenario is for
}

TEST(SimulatorTest, BadOptionsAndOutputFoldersAreErrors) {
  SimulationOptions options = SmallFlight();
  options.scale = 0.0;
  EXPECT_THROW(SimulateFlight(options, FreshDir("bad")), Error);
  options = SmallFlight();
  const std::string file = (fs::current_path() / "not_a_folder").string();
  WriteFileAtomically(file, "x");
  EXPECT_THROW(SimulateFlight(options, file), Error);
}

TEST(SimulatorTest, CancelLeavesNoPartialFiles) {
  CancelFlag cancel;
  cancel.Cancel();
  const std::string dir = FreshDir("cancelled");
  EXPECT_THROW(SimulateFlight(SmallFlight(), dir, &cancel), Cancelled);
  EXPECT_FALSE(fs::exists(fs::path(dir) / "lidar.pcap"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "flight.yaml"));
}

}  // namespace
}  // namespace boresight

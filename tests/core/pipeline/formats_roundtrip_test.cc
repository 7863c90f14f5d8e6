// Round trips through the robotics formats: a simulated flight (pcap + SBET) rewritten as PCD
// sweeps + pose text loads as the same flight (same points, times within float64's Unix-time
// resolution, same coordinates, same poses) and calibrates to the same answer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "core/flight/flight.h"
#include "core/pipeline/pipeline.h"
#include "core/sim/flight_export.h"
#include "core/sim/simulator.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;

// Unix seconds (~1.78e9) in float64 resolve 0.24 us; the export rounds once.
constexpr double kUnixTimeToleranceS = 2.5e-7;

struct SimulatedFlight {
  std::string manifest;
  SimulationTruth truth;
};

SimulatedFlight Simulate(const std::string& scenario, std::uint64_t seed, double scale) {
  SimulationOptions options = ScenarioOptions(scenario);
  options.seed = seed;
  options.scale = scale;
  const std::string dir = "roundtrip-" + scenario + "-" + std::to_string(seed);
  SimulatedFlight flight;
  flight.manifest = SimulateFlight(options, dir).manifest_path;
  flight.truth = ReadSimulationTruth((fs::path(dir) / "truth.yaml").string());
  return flight;
}

void ExpectSameFlight(const Flight& a, const Flight& b, double time_tolerance_s) {
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(a.stats.points_read, b.stats.points_read);
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    ASSERT_NEAR(a.points[i].time_gps_sow, b.points[i].time_gps_sow, time_tolerance_s) << i;
    ASSERT_EQ(a.points[i].point_in_lidar_m, b.points[i].point_in_lidar_m) << i;
    ASSERT_EQ(a.points[i].intensity, b.points[i].intensity) << i;
    ASSERT_EQ(a.points[i].laser_id, b.points[i].laser_id) << i;
  }
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  EXPECT_NEAR(a.trajectory.frame().origin().latitude_rad,
              b.trajectory.frame().origin().latitude_rad, 1e-15);
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    ASSERT_NEAR(a.trajectory.time(i), b.trajectory.time(i), std::max(time_tolerance_s, 1e-9)) << i;
    ASSERT_LT((a.trajectory.position_in_local_m(i) - b.trajectory.position_in_local_m(i)).norm(),
              1e-7)
        << i;
    ASSERT_LT(RotationAngleBetween(a.trajectory.local_from_body(i).rotation,
                                   b.trajectory.local_from_body(i).rotation),
              1e-11)
        << i;
  }
}

void ExpectSameCalibration(const CalibrationResult& a, const CalibrationResult& b,
                           double max_sigmas) {
  ASSERT_TRUE(a.usable) << a.message;
  ASSERT_TRUE(b.usable) << b.message;
  const auto sigma = a.solve.Sigma();
  for (int i = 0; i < 6; ++i) {
    std::cout << Extrinsics::ParameterName(i) << ": " << a.estimate[i] << " vs " << b.estimate[i]
              << " (" << std::abs(a.estimate[i] - b.estimate[i]) / sigma[i] << " sigma)\n";
    EXPECT_LE(std::abs(a.estimate[i] - b.estimate[i]), max_sigmas * sigma[i])
        << Extrinsics::ParameterName(i);
  }
}

TEST(FormatsRoundTrip, PcdSweepsAndPoseTextLoadAndCalibrateAsThePcapFlight) {
  const SimulatedFlight sim = Simulate("thesis", 5, 0.3);
  FlightExportOptions export_options;
  export_options.gps_week = sim.truth.gps_week;
  export_options.time_system = TimeSystem::kUnix;  // as drivers write them
  const FlightExportSummary exported =
      ExportFlightAsPcdSweeps(sim.manifest, "roundtrip-thesis-5-pcd", export_options);
  const Flight pcap = LoadFlight(sim.manifest, LoadFlightOptions());
  const Flight pcd = LoadFlight(exported.manifest_path, LoadFlightOptions());
  EXPECT_EQ(pcd.manifest.lidar.format, "pcd-sweeps");
  EXPECT_EQ(pcd.manifest.trajectory.format, "pose-text");
  EXPECT_EQ(exported.points, pcap.stats.points_read);  // the sim's points are all in range
  EXPECT_GT(exported.sweeps, 10u);
  EXPECT_EQ(pcd.stats.lidar.data_packets, exported.sweeps);
  ExpectSameFlight(pcap, pcd, kUnixTimeToleranceS);

  // Written with GPS seconds of week (exact), the sweeps with the original SBET are the same
  // flight to the bit and calibrate to the same answer. (With Unix times the 0.24 us rounding
  // alone moved this short flight's answer by up to 0.9 sigma: the solver's point sample is
  // not continuous in the points' times.)
  export_options.time_system = TimeSystem::kGpsSow;
  const FlightExportSummary exact =
      ExportFlightAsPcdSweeps(sim.manifest, "roundtrip-thesis-5-pcd-sow", export_options);
  FlightManifest sweeps_and_sbet = LoadFlightManifest(exact.manifest_path);
  sweeps_and_sbet.trajectory = pcap.manifest.trajectory;
  SaveFlightManifest(sweeps_and_sbet, "roundtrip-thesis-5-pcd-sow/flight-sbet.yaml");
  const Flight pcd_sbet =
      LoadFlight("roundtrip-thesis-5-pcd-sow/flight-sbet.yaml", LoadFlightOptions());
  ExpectSameFlight(pcap, pcd_sbet, 0.0);
  const CalibrationResult from_pcap = RunCalibration(pcap, PipelineOptions());
  ExpectSameCalibration(from_pcap, RunCalibration(pcd_sbet, PipelineOptions()), 1e-9);

  // The pose text carries no velocities: they come from pose differences (the SBET's were the
  // simulator's true motion), which moves the flight lines' ends and the time-offset solve's
  // motion a little. Measured: up to 0.64 sigma (y) on this short flight.
  const Flight pcd_poses = LoadFlight(exact.manifest_path, LoadFlightOptions());
  ExpectSameFlight(pcap, pcd_poses, 1e-9);
  ExpectSameCalibration(from_pcap, RunCalibration(pcd_poses, PipelineOptions()), 2.0);
}

TEST(FormatsRoundTrip, ExportRefusesItsSourceFolder) {
  const SimulatedFlight sim = Simulate("thesis", 6, 0.05);
  FlightExportOptions options;
  options.gps_week = sim.truth.gps_week;
  try {
    ExportFlightAsPcdSweeps(sim.manifest, fs::path(sim.manifest).parent_path().string(), options);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("must not be the source flight's folder"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace boresight

// End to end on small simulated flights: simulate (pcap + SBET + manifest), load, calibrate,
// compare with the truth. The full sweep (recommended scenario, scale 1) is
// benchmarks/calibration_accuracy.py.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "core/flight/flight.h"
#include "core/pipeline/calibration_io.h"
#include "core/pipeline/pipeline.h"
#include "core/sim/simulator.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

std::string Simulate(const std::string& scenario, std::uint64_t seed, double scale) {
  SimulationOptions options = ScenarioOptions(scenario);
  options.seed = seed;
  options.scale = scale;
  const std::string dir = scenario + "-" + std::to_string(seed);
  return SimulateFlight(options, dir).manifest_path;
}

TEST(EndToEnd, ThesisScenarioReachesTheThesisAnglesOnSeveralSeeds) {
  for (std::uint64_t seed : {1u, 2u}) {
    const std::string manifest = Simulate("thesis", seed, 0.3);
    const SimulationTruth truth = ReadSimulationTruth(
        (std::filesystem::path(manifest).parent_path() / "truth.yaml").string());
    const Flight flight = LoadFlight(manifest, LoadFlightOptions());
    const CalibrationResult result = RunCalibration(flight, PipelineOptions());
    ASSERT_TRUE(result.usable) << result.message;
    std::cout << "seed " << seed << ": " << result.BriefReport();
    const auto sigma = result.solve.Sigma();
    for (int i = 0; i < 6; ++i) {
      const double error = std::abs(result.estimate[i] - truth.body_from_lidar[i]);
      if (i < 3) {
        EXPECT_LT(error, 0.041) << Extrinsics::ParameterName(i) << " seed " << seed;
      } else {
        EXPECT_TRUE(error < 0.13 || !result.solve.observability.parameters[i].determined)
            << Extrinsics::ParameterName(i) << " seed " << seed;
      }
      EXPECT_LE(error, 3.0 * sigma[i]) << Extrinsics::ParameterName(i) << " seed " << seed;
      // No processing beats the flight's information floor (all the planes' points).
      if (result.solve.observability.parameters[i].determined) {
        EXPECT_LE(result.information_floor.sigma(i), sigma[i])
            << Extrinsics::ParameterName(i) << " seed " << seed;
      }
    }
    ASSERT_TRUE(result.information_floor.computed);
    EXPECT_GT(result.information_floor.points, result.solve.point_count);
    // The files: written, read back, with the inputs' checksums.
    const std::string out = "thesis-" + std::to_string(seed) + "-calibration.yaml";
    WriteCalibrationYaml(result, out);
    const CalibrationFile file = ReadCalibrationYaml(out);
    EXPECT_NEAR(file.body_from_lidar.roll_deg, result.estimate.roll_deg, 1e-9);
    ASSERT_GE(file.inputs.size(), 3u);
    EXPECT_EQ(file.inputs[0].sha256, Sha256OfFile(flight.manifest.manifest_path));
  }
}

TEST(EndToEnd, SameFlightSameOptionsSameAnswer) {
  const std::string manifest = Simulate("thesis", 3, 0.3);
  const Flight flight = LoadFlight(manifest, LoadFlightOptions());
  const CalibrationResult a = RunCalibration(flight, PipelineOptions());
  const CalibrationResult b = RunCalibration(flight, PipelineOptions());
  ASSERT_TRUE(a.usable) << a.message;
  for (int i = 0; i < 6; ++i) EXPECT_EQ(a.estimate[i], b.estimate[i]);
}

TEST(EndToEnd, AFlightWithoutLinesGivesNoCalibration) {
  const std::string manifest = Simulate("thesis", 4, 0.3);
  const Flight flight = LoadFlight(manifest, LoadFlightOptions());
  PipelineOptions options;
  options.segmentation.min_duration_s = 1000.0;  // no line is that long
  const CalibrationResult result = RunCalibration(flight, options);
  EXPECT_FALSE(result.usable);
  EXPECT_NE(result.message.find("usable flight lines"), std::string::npos);
  EXPECT_THROW(WriteCalibrationYaml(result, "none.yaml"), Error);
  EXPECT_FALSE(std::filesystem::exists("none.yaml"));
}

}  // namespace
}  // namespace boresight

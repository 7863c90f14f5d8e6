// The core API refuses implausible initial extrinsics and non-finite options before any work,
// with the key in the message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <limits>

#include "core/flight/flight.h"
#include "core/pipeline/pipeline.h"
#include "core/util/error.h"
#include "tests/core/calibration/synthetic_flight.h"

namespace boresight {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::function<void()>& run) {
  try {
    run();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(InputLimits, InitialExtrinsicProblemDrawsTheLine) {
  EXPECT_EQ(InitialExtrinsicProblem(3, 10.0), "");
  EXPECT_EQ(InitialExtrinsicProblem(5, -10.0), "");
  EXPECT_EQ(InitialExtrinsicProblem(0, 360.0), "");
  EXPECT_EQ(InitialExtrinsicProblem(2, -360.0), "");
  EXPECT_THAT(InitialExtrinsicProblem(4, 10.001), HasSubstr("beyond the +-10 m"));
  EXPECT_THAT(InitialExtrinsicProblem(1, 360.5), HasSubstr("outside +-360 deg"));
  EXPECT_THAT(InitialExtrinsicProblem(3, std::numeric_limits<double>::quiet_NaN()),
              HasSubstr("must be finite"));
  EXPECT_THAT(InitialExtrinsicProblem(0, -std::numeric_limits<double>::infinity()),
              HasSubstr("must be finite"));
}

TEST(InputLimits, RunCalibrationOnCloudsRefusesAHugeLeverArmAtOnce) {
  auto spec = testing::RichSpec(21);
  for (auto& line : spec.lines) line.duration_s = 4.0;
  const auto flight = testing::MakeSyntheticFlight(spec);
  Extrinsics initial = spec.truth;
  initial.x_m = 1e6;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THAT(ErrorOf([&] { RunCalibrationOnClouds(flight.clouds, initial, PipelineOptions()); }),
              HasSubstr("key 'initial_body_from_lidar.x_m': 1e+06 m is beyond"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
  initial = spec.truth;
  initial.roll_deg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ErrorOf([&] { RunCalibrationOnClouds(flight.clouds, initial, PipelineOptions()); }),
              HasSubstr("key 'initial_body_from_lidar.roll_deg': must be finite"));
}

TEST(InputLimits, RunCalibrationNamesTheManifestOfABadInitialValue) {
  Flight flight;
  flight.manifest.manifest_path = "/flights/f1/flight.yaml";
  flight.manifest.initial_body_from_lidar.yaw_deg = 720;
  EXPECT_THAT(ErrorOf([&] { RunCalibration(flight, PipelineOptions()); }),
              HasSubstr("/flights/f1/flight.yaml: key 'initial_body_from_lidar.yaw_deg': 720 "
                        "deg is outside"));
}

TEST(InputLimits, OptionsCheckRefusesNonFiniteNumbers) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PipelineOptions options;
  EXPECT_NO_THROW(options.Check());
  options.planes.voxel_size_m = inf;  // passes ">= 0"
  EXPECT_THAT(ErrorOf([&] { options.Check(); }),
              HasSubstr("option planes.voxel_size_m must be finite, got inf"));
  options = PipelineOptions();
  options.solver.trajectory_sigma_m = nan;
  EXPECT_THAT(ErrorOf([&] { options.Check(); }), HasSubstr("solver.trajectory_sigma_m"));
  options = PipelineOptions();
  options.line_cloud.max_range_m = inf;
  EXPECT_THAT(ErrorOf([&] { options.Check(); }), HasSubstr("line_cloud.max_range_m"));
}

}  // namespace
}  // namespace boresight

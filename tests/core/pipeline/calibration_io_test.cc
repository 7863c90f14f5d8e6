#include "core/pipeline/calibration_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

CalibrationResult MakeResult() {
  CalibrationResult r;
  r.usable = true;
  r.flight_name = "unit";
  r.software_version = "0.1.0";
  r.initial.roll_deg = 90;
  r.estimate.roll_deg = 90.5;
  r.estimate.pitch_deg = -1.25;
  r.estimate.yaw_deg = 88.125;
  r.estimate.x_m = 0.12;
  r.estimate.y_m = -0.04;
  r.estimate.z_m = 0.21;
  r.solve.covariance.setZero();
  for (int i = 0; i < 6; ++i) r.solve.covariance(i, i) = 1e-6 * (i + 1);
  r.solve.covariance(5, 5) = std::numeric_limits<double>::infinity();
  r.solve.correlation.setIdentity();
  r.solve.correlation(1, 3) = r.solve.correlation(3, 1) = 0.9;
  r.solve.observability.parameters[5].determined = false;
  r.solve.observability.parameters[5].advice = "lever arm z is not determined by this flight.";
  r.options.solver.fixed[2] = true;
  r.inputs.push_back({"manifest", "/data/flight.yaml", 123, "abc"});
  r.history.resize(2);
  FlightLine line;
  line.id = 4;
  r.lines.push_back(line);
  return r;
}

TEST(CalibrationIo, YamlRoundTrip) {
  const CalibrationResult r = MakeResult();
  const std::string path = "calibration_roundtrip.yaml";
  WriteCalibrationYaml(r, path);
  const CalibrationFile f = ReadCalibrationYaml(path);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f.body_from_lidar[i], r.estimate[i], 1e-12);
  EXPECT_NEAR(f.sigma[0], 1e-3, 1e-12);
  EXPECT_TRUE(std::isinf(f.sigma[5]));
  EXPECT_FALSE(f.determined[5]);
  EXPECT_TRUE(f.determined[0]);
  EXPECT_TRUE(f.fixed[2]);
  EXPECT_TRUE(f.options.solver.fixed[2]);
  EXPECT_NEAR(f.correlation(1, 3), 0.9, 1e-12);
  EXPECT_EQ(f.flight_name, "unit");
  ASSERT_EQ(f.inputs.size(), 1u);
  EXPECT_EQ(f.inputs[0].sha256, "abc");
  const std::string text = ReadWholeFile(path);
  EXPECT_NE(text.find("quaternion_wxyz"), std::string::npos);
  EXPECT_NE(text.find("convention"), std::string::npos);
}

TEST(CalibrationIo, JsonReportParsesAndHasNullForUndetermined) {
  const auto j = nlohmann::json::parse(CalibrationReportJson(MakeResult()));
  EXPECT_DOUBLE_EQ(j["body_from_lidar"]["roll_deg"].get<double>(), 90.5);
  EXPECT_TRUE(j["body_from_lidar"]["sigma"]["z_m"].is_null());
  EXPECT_EQ(j["history"].size(), 2u);
  EXPECT_EQ(j["correlation"].size(), 6u);
}

TEST(CalibrationIo, NothingIsWrittenForAFailedRun) {
  CalibrationResult r = MakeResult();
  r.usable = false;
  r.message = "no planes";
  const std::string path = "failed_calibration.yaml";
  std::filesystem::remove(path);
  EXPECT_THROW(WriteCalibrationYaml(r, path), Error);
  EXPECT_THROW(CalibrationReportJson(r), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(CalibrationIo, BadFilesGiveClearErrors) {
  EXPECT_THROW(ParseCalibrationYaml("boresight_calibration: 2\n", "x.yaml"), Error);
  try {
    ParseCalibrationYaml("boresight_calibration: 1\nbody_from_lidar: {roll_deg: 1}\n", "x.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("sigma"), std::string::npos);
  }
  EXPECT_THROW(ReadCalibrationYaml("does-not-exist.yaml"), Error);
}

}  // namespace
}  // namespace boresight

// `boresight calibrate` refuses implausible initial values and non-finite numbers at once:
// a clear error naming the file and the key, a non-zero exit, nothing written (an existing
// output file is left as it was).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/app/cli_run.h"

namespace {

using boresight::testing::CliRun;
using boresight::testing::RunCli;

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A manifest over real sample recordings (a 16-beam pcap and an SBET) in a fresh folder.
class CliInputLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::absolute(std::string("limits_") +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    out_ = folder_ / "calibration.yaml";
    std::ofstream(out_) << "previous calibration\n";
  }

  std::string Manifest(const std::string& time_block, const std::string& extrinsics) {
    const fs::path path = folder_ / "flight.yaml";
    std::ofstream(path) << "boresight_flight: 1\n"
                        << "lidar:\n"
                        << "  path: " BORESIGHT_REAL_DATA_DIR
                           "/mrpt-velodyne/sample_velodyne_vlp16_gps.pcap\n"
                        << "  format: velodyne-pcap\n"
                        << "trajectory:\n"
                        << "  path: " BORESIGHT_REAL_DATA_DIR "/leeward-aerial/sbet.out\n"
                        << "  format: sbet\n"
                        << time_block << "initial_body_from_lidar: " << extrinsics << "\n";
    return path.string();
  }

  CliRun Calibrate(const std::string& manifest, const std::string& extra = "") {
    return RunCli("calibrate " + manifest + " --out " + out_.string() + " --report " +
                  (folder_ / "report.json").string() + " " + extra);
  }

  // Exit 1 with the message, quickly, and nothing written.
  void ExpectRefused(const CliRun& run, const std::string& file, const std::string& key,
                     const std::string& problem) {
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_THAT(run.output, HasSubstr(file));
    EXPECT_THAT(run.output, HasSubstr(key));
    EXPECT_THAT(run.output, HasSubstr(problem));
    EXPECT_LT(run.seconds, 10.0);
    EXPECT_EQ(ReadFile(out_), "previous calibration\n");
    EXPECT_FALSE(fs::exists(folder_ / "report.json"));
    for (const auto& entry : fs::directory_iterator(folder_)) {
      EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr(".tmp"))) << "partial file";
    }
  }

  fs::path folder_;
  fs::path out_;
};

TEST_F(CliInputLimitsTest, LeverArmOfAMillionMetresIsRefusedAtOnce) {
  const std::string manifest =
      Manifest("", "{roll_deg: 0, pitch_deg: 0, yaw_deg: 0, x_m: 1e6, y_m: 0, z_m: 0}");
  ExpectRefused(Calibrate(manifest), manifest, "initial_body_from_lidar.x_m",
                "1e+06 m is beyond the +-10 m");
}

TEST_F(CliInputLimitsTest, LeverArmJustBeyondTenMetresIsRefused) {
  const std::string manifest = Manifest("", "{z_m: -10.5}");
  ExpectRefused(Calibrate(manifest), manifest, "initial_body_from_lidar.z_m",
                "-10.5 m is beyond the +-10 m");
}

TEST_F(CliInputLimitsTest, AngleOutsidePlusMinus360IsRefused) {
  const std::string manifest = Manifest("", "{yaw_deg: 400}");
  ExpectRefused(Calibrate(manifest), manifest, "initial_body_from_lidar.yaw_deg",
                "400 deg is outside +-360 deg");
}

TEST_F(CliInputLimitsTest, NanAndInfinityInTheManifestAreRefused) {
  std::string manifest = Manifest("", "{pitch_deg: .nan}");
  ExpectRefused(Calibrate(manifest), manifest, "initial_body_from_lidar.pitch_deg",
                "must be finite");
  manifest = Manifest("", "{y_m: -.inf}");
  ExpectRefused(Calibrate(manifest), manifest, "initial_body_from_lidar.y_m", "must be finite");
  manifest = Manifest("time: {lidar_time_offset_s: .inf}\n", "{}");
  ExpectRefused(Calibrate(manifest), manifest, "time.lidar_time_offset_s", "must be finite");
}

TEST_F(CliInputLimitsTest, NanInAnOptionsFileIsRefused) {
  const std::string manifest = Manifest("", "{}");
  const std::string options = (folder_ / "options.yaml").string();
  std::ofstream(options) << "planes:\n  distance_threshold_m: .nan\n";
  ExpectRefused(Calibrate(manifest, "--options " + options), options, "planes.distance_threshold_m",
                "is not a number");
}

TEST_F(CliInputLimitsTest, InfinityInASetOptionIsRefused) {
  const std::string manifest = Manifest("", "{}");
  ExpectRefused(Calibrate(manifest, "--set solver.loss_scale_m=inf"), "option",
                "solver.loss_scale_m", "is not a number");
  ExpectRefused(Calibrate(manifest, "--set planes.voxel_size_m=1e999"), "option",
                "planes.voxel_size_m", "is not a number");
}

}  // namespace

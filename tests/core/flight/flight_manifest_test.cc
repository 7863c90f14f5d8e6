#include "core/flight/flight_manifest.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

// A folder with the files a manifest refers to.
class FlightManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::absolute(std::string("manifest_") +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_ / "data");
    Touch(folder_ / "lidar.pcap");
    Touch(folder_ / "data" / "trajectory.out");
    Touch(folder_ / "VLP-16.xml");
  }
  static void Touch(const fs::path& p) { std::ofstream(p) << "x"; }

  std::string Write(const std::string& text) {
    const std::string path = (folder_ / "flight.yaml").string();
    std::ofstream(path) << text;
    return path;
  }

  std::string ErrorOf(const std::string& text) {
    const std::string path = Write(text);
    try {
      LoadFlightManifest(path);
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path));
      return e.what();
    }
    return "no error";
  }

  static std::string Valid() {
    return "boresight_flight: 1\n"
           "name: demo\n"
           "lidar:\n"
           "  path: lidar.pcap\n"
           "  format: velodyne-pcap\n"
           "  model: VLP-16\n"
           "  calibration_xml: \"\"\n"
           "  return_mode: strongest\n"
           "trajectory:\n"
           "  path: data/trajectory.out\n"
           "  format: sbet\n"
           "time:\n"
           "  leap_seconds: 18\n"
           "  lidar_time_offset_s: 0.25\n"
           "initial_body_from_lidar: {roll_deg: 0, pitch_deg: 75, yaw_deg: 90, x_m: 0, y_m: 0, "
           "z_m: 0.36}\n";
  }

  static std::string Replace(std::string text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  }

  fs::path folder_;
};

TEST_F(FlightManifestTest, LoadsTheDocumentedExample) {
  const FlightManifest m = LoadFlightManifest(Write(Valid()));
  EXPECT_EQ(m.schema_version, 1);
  EXPECT_EQ(m.name, "demo");
  EXPECT_EQ(m.lidar.path, (folder_ / "lidar.pcap").string());
  EXPECT_EQ(m.trajectory.path, (folder_ / "data" / "trajectory.out").string());
  EXPECT_EQ(m.lidar.format, "velodyne-pcap");
  EXPECT_EQ(m.lidar.model, "VLP-16");
  EXPECT_EQ(m.lidar.calibration_xml, "");
  EXPECT_EQ(m.trajectory.format, "sbet");
  EXPECT_EQ(m.leap_seconds, 18);
  EXPECT_DOUBLE_EQ(m.lidar_time_offset_s, 0.25);
  EXPECT_DOUBLE_EQ(m.initial_body_from_lidar.pitch_deg, 75.0);
  EXPECT_DOUBLE_EQ(m.initial_body_from_lidar.z_m, 0.36);
  EXPECT_EQ(m.manifest_path, (folder_ / "flight.yaml").string());
}

TEST_F(FlightManifestTest, AFlightsFolderStandsForItsFlightYaml) {
  Write(Valid());
  const FlightManifest m = LoadFlightManifest(folder_.string());
  EXPECT_EQ(m.manifest_path, (folder_ / "flight.yaml").string());
  EXPECT_EQ(m.lidar.path, (folder_ / "lidar.pcap").string());
  // A folder without one is named, and so is what to give instead.
  try {
    LoadFlightManifest((folder_ / "data").string());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr((folder_ / "data").string()),
                                HasSubstr("is a folder without a flight.yaml")));
  }
  // Errors inside the manifest name the manifest, not the folder.
  Write(Replace(Valid(), "format: sbet", "format: nonsense"));
  try {
    LoadFlightManifest(folder_.string());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr((folder_ / "flight.yaml").string()));
  }
}

TEST_F(FlightManifestTest, OptionalKeysTakeDefaults) {
  const FlightManifest m = LoadFlightManifest(
      Write("boresight_flight: 1\nlidar: {path: lidar.pcap, format: velodyne-pcap}\n"
            "trajectory: {path: data/trajectory.out, format: sbet}\n"));
  EXPECT_EQ(m.lidar.model, "VLP-16");
  EXPECT_EQ(m.leap_seconds, 18);
  EXPECT_EQ(m.lidar_time_offset_s, 0.0);
  EXPECT_EQ(m.initial_body_from_lidar.yaw_deg, 0.0);
}

TEST_F(FlightManifestTest, SaveLoadRoundTrip) {
  FlightManifest m;
  m.name = "round trip: \"quoted\"";
  m.lidar.path = (folder_ / "lidar.pcap").string();
  m.lidar.model = "HDL-32E";
  m.lidar.calibration_xml = (folder_ / "VLP-16.xml").string();
  m.lidar.return_mode = "dual";
  m.trajectory.path = (folder_ / "data" / "trajectory.out").string();
  m.leap_seconds = 17;
  m.lidar_time_offset_s = -0.1234567890123;
  m.initial_body_from_lidar = Extrinsics{5.0000000001, 77.0, 95.0, 0.05, 0.1, 0.3};
  const std::string path = (folder_ / "flight.yaml").string();
  SaveFlightManifest(m, path);
  const std::string text = ReadWholeFile(path);
  EXPECT_THAT(text, HasSubstr("path: lidar.pcap"));
  EXPECT_THAT(text, HasSubstr("path: data/trajectory.out"));
  EXPECT_THAT(text, Not(HasSubstr(folder_.string())));

  const FlightManifest back = LoadFlightManifest(path);
  EXPECT_EQ(back.name, m.name);
  EXPECT_EQ(back.lidar.path, m.lidar.path);
  EXPECT_EQ(back.lidar.model, m.lidar.model);
  EXPECT_EQ(back.lidar.calibration_xml, m.lidar.calibration_xml);
  EXPECT_EQ(back.lidar.return_mode, m.lidar.return_mode);
  EXPECT_EQ(back.trajectory.path, m.trajectory.path);
  EXPECT_EQ(back.leap_seconds, 17);
  EXPECT_EQ(back.lidar_time_offset_s, m.lidar_time_offset_s);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(back.initial_body_from_lidar[i], m.initial_body_from_lidar[i]) << i;
  }
}

TEST_F(FlightManifestTest, PathsOutsideTheFolderStayAbsolute) {
  const fs::path other = fs::absolute("manifest_elsewhere");
  fs::create_directories(other);
  Touch(other / "far.out");
  FlightManifest m;
  m.lidar.path = (folder_ / "lidar.pcap").string();
  m.trajectory.path = (other / "far.out").string();
  const std::string path = (folder_ / "flight.yaml").string();
  SaveFlightManifest(m, path);
  EXPECT_THAT(ReadWholeFile(path), HasSubstr((other / "far.out").string()));
  EXPECT_EQ(LoadFlightManifest(path).trajectory.path, (other / "far.out").string());
}

TEST_F(FlightManifestTest, MissingKeyIsNamed) {
  EXPECT_THAT(ErrorOf(Replace(Valid(), "  path: lidar.pcap\n", "")),
              AllOf(HasSubstr("key 'lidar.path'"), HasSubstr("missing")));
  EXPECT_THAT(ErrorOf(Replace(Valid(), "boresight_flight: 1\n", "")),
              AllOf(HasSubstr("key 'boresight_flight'"), HasSubstr("missing")));
  EXPECT_THAT(ErrorOf(Replace(Valid(), "  format: sbet\n", "")),
              HasSubstr("key 'trajectory.format'"));
}

TEST_F(FlightManifestTest, BadTypeIsNamedWithItsLine) {
  EXPECT_THAT(ErrorOf(Replace(Valid(), "leap_seconds: 18", "leap_seconds: eighteen")),
              AllOf(HasSubstr("line 13"), HasSubstr("key 'time.leap_seconds'"),
                    HasSubstr("must be an integer, got 'eighteen'")));
  EXPECT_THAT(ErrorOf(Replace(Valid(), "pitch_deg: 75", "pitch_deg: [75]")),
              AllOf(HasSubstr("initial_body_from_lidar.pitch_deg"), HasSubstr("a number")));
  EXPECT_THAT(ErrorOf(Replace(Valid(), "boresight_flight: 1", "boresight_flight: 1.5")),
              HasSubstr("key 'boresight_flight': must be an integer"));
  EXPECT_THAT(ErrorOf("boresight_flight: 1\nlidar: 3\n"
                      "trajectory: {path: data/trajectory.out, format: sbet}\n"),
              AllOf(HasSubstr("line 2"), HasSubstr("key 'lidar': must be a map")));
}

TEST_F(FlightManifestTest, MissingReferencedFileIsNamed) {
  EXPECT_THAT(ErrorOf(Replace(Valid(), "data/trajectory.out", "data/nope.out")),
              AllOf(HasSubstr("key 'trajectory.path'"), HasSubstr("'data/nope.out' does not exist"),
                    HasSubstr((folder_ / "data" / "nope.out").string())));
  EXPECT_THAT(ErrorOf(Replace(Valid(), "calibration_xml: \"\"", "calibration_xml: missing.xml")),
              HasSubstr("key 'lidar.calibration_xml'"));
}

TEST_F(FlightManifestTest, RejectsOtherSchemaVersionsValuesAndUnknownKeys) {
  EXPECT_THAT(ErrorOf(Replace(Valid(), "boresight_flight: 1", "boresight_flight: 2")),
              AllOf(HasSubstr("line 1"), HasSubstr("schema version 2 is not supported")));
  EXPECT_THAT(ErrorOf(Replace(Valid(), "model: VLP-16", "model: VLP-64")),
              AllOf(HasSubstr("key 'lidar.model'"), HasSubstr("'VLP-64' is not one of")));
  EXPECT_THAT(ErrorOf(Replace(Valid(), "format: sbet", "format: csv")),
              HasSubstr("key 'trajectory.format': 'csv' is not one of: sbet, novatel-ascii"));
  EXPECT_THAT(ErrorOf(Replace(Valid(), "lidar_time_offset_s", "lidar_time_ofset_s")),
              AllOf(HasSubstr("key 'time.lidar_time_ofset_s'"), HasSubstr("unknown key")));
}

TEST_F(FlightManifestTest, TrajectoryErrorIsOptionalAndChecked) {
  EXPECT_LT(LoadFlightManifest(Write(Valid())).trajectory.position_error_sigma_m, 0);  // unstated
  const std::string stated = Replace(Valid(), "  format: sbet\n",
                                     "  format: sbet\n  position_error_sigma_m: 0.025\n"
                                     "  position_error_correlation_time_s: 90\n");
  const FlightManifest m = LoadFlightManifest(Write(stated));
  EXPECT_DOUBLE_EQ(m.trajectory.position_error_sigma_m, 0.025);
  EXPECT_DOUBLE_EQ(m.trajectory.position_error_correlation_time_s, 90);
  const std::string path = (folder_ / "saved.yaml").string();
  SaveFlightManifest(m, path);
  const FlightManifest back = LoadFlightManifest(path);
  EXPECT_DOUBLE_EQ(back.trajectory.position_error_sigma_m, 0.025);
  EXPECT_DOUBLE_EQ(back.trajectory.position_error_correlation_time_s, 90);
  EXPECT_THAT(ErrorOf(Replace(stated, "sigma_m: 0.025", "sigma_m: -1")),
              AllOf(HasSubstr("trajectory.position_error_sigma_m"), HasSubstr(">= 0")));
  EXPECT_THAT(ErrorOf(Replace(stated, "time_s: 90", "time_s: 0")),
              AllOf(HasSubstr("trajectory.position_error_correlation_time_s"), HasSubstr("> 0 s")));
}

TEST_F(FlightManifestTest, SyntaxErrorsAndMissingManifest) {
  EXPECT_THAT(ErrorOf("boresight_flight: 1\nlidar: {path: [\n"), HasSubstr("not valid YAML"));
  EXPECT_THAT(ErrorOf("- just\n- a list\n"), HasSubstr("not a flight manifest"));
  try {
    LoadFlightManifest((folder_ / "absent.yaml").string());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("absent.yaml"), HasSubstr("not found")));
  }
}

}  // namespace
}  // namespace boresight

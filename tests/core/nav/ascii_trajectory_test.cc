#include "core/nav/ascii_trajectory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "core/nav/sbet.h"
#include "core/util/error.h"

namespace boresight {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string ErrorOf(const std::string& path) {
  try {
    ReadNovatelAscii(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

std::string WriteText(const std::string& name, const std::string& text) {
  std::ofstream(name) << text;
  return name;
}

// The leeward SBET exported as Inertial-Explorer-style text (degrees, 1e-9 deg and mm
// resolution) reads back to the same trajectory.
TEST(AsciiTrajectoryTest, ReadsAnExportOfARealTrajectory) {
  const std::vector<NavRecord> sbet =
      ReadSbet(std::string(BORESIGHT_REAL_DATA_DIR) + "/leeward-aerial/sbet.out");
  {
    std::FILE* f = std::fopen("leeward.txt", "w");
    std::fprintf(f, "Project: leeward, exported\n# a comment\n\n");
    std::fprintf(f,
                 "GPSTime(sec), Latitude(deg), Longitude(deg), H-Ell(m), VNorth, VEast, VUp, "
                 "Roll(deg), Pitch(deg), Heading(deg)\n");
    std::fprintf(f, "(sec) (deg) (deg) (m) (m/s) (m/s) (m/s) (deg) (deg) (deg)\n");
    for (const NavRecord& r : sbet) {
      std::fprintf(f, "%.6f, %.10f, %.10f, %.4f, %.4f, %.4f, %.4f, %.9f, %.9f, %.9f\n",
                   r.time_gps_sow, RadToDeg(r.position.latitude_rad),
                   RadToDeg(r.position.longitude_rad), r.position.height_m, r.velocity_ned_mps.x(),
                   r.velocity_ned_mps.y(), -r.velocity_ned_mps.z(), RadToDeg(r.roll_rad),
                   RadToDeg(r.pitch_rad), RadToDeg(r.heading_rad));
    }
    std::fclose(f);
  }
  const std::vector<NavRecord> ascii = ReadNovatelAscii("leeward.txt");
  ASSERT_EQ(ascii.size(), sbet.size());
  for (std::size_t i = 0; i < sbet.size(); ++i) {
    EXPECT_NEAR(ascii[i].time_gps_sow, sbet[i].time_gps_sow, 1e-6);
    EXPECT_NEAR(ascii[i].position.latitude_rad, sbet[i].position.latitude_rad, 1e-11);
    EXPECT_NEAR(ascii[i].position.longitude_rad, sbet[i].position.longitude_rad, 1e-11);
    EXPECT_NEAR(ascii[i].position.height_m, sbet[i].position.height_m, 1e-4);
    EXPECT_NEAR(ascii[i].heading_rad, sbet[i].heading_rad, 1e-10);
    EXPECT_NEAR(ascii[i].pitch_rad, sbet[i].pitch_rad, 1e-10);
    EXPECT_NEAR(ascii[i].roll_rad, sbet[i].roll_rad, 1e-10);
    EXPECT_LT((ascii[i].velocity_ned_mps - sbet[i].velocity_ned_mps).norm(), 1e-3);
  }
}

TEST(AsciiTrajectoryTest, ColumnsAreFoundByNameInAnyOrder) {
  WriteText("reordered.txt",
            "Heading Pitch Roll H-Ell Lon Lat SOW\n"
            "-170.0 1.0 2.0 100.0 -8.5 41.25 1000.0\n"
            "190.0 1.0 2.0 100.0 -8.5 41.25 1000.5\n");
  const std::vector<NavRecord> r = ReadNovatelAscii("reordered.txt");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_DOUBLE_EQ(r[0].time_gps_sow, 1000.0);
  EXPECT_NEAR(RadToDeg(r[0].position.latitude_rad), 41.25, 1e-12);
  EXPECT_NEAR(RadToDeg(r[0].position.longitude_rad), -8.5, 1e-12);
  EXPECT_NEAR(RadToDeg(r[0].heading_rad), -170.0, 1e-12);
  EXPECT_NEAR(RadToDeg(r[1].heading_rad), -170.0, 1e-12);  // 190 deg wraps
  EXPECT_NEAR(RadToDeg(r[1].roll_rad), 2.0, 1e-12);
  EXPECT_EQ(r[0].velocity_ned_mps, Eigen::Vector3d::Zero());  // no velocity columns
}

// The pjlab "NovAtel" file holds 3x4 pose matrices relative to the first pose, keyed by
// sweep name: no geodetic position, so it is refused with a clear message.
TEST(AsciiTrajectoryTest, RejectsRelativePoseMatrixFiles) {
  const std::string path =
      std::string(BORESIGHT_REAL_DATA_DIR) + "/pjlab-lidar2imu/NovAtel-pose-lidar-time.txt";
  EXPECT_THAT(ErrorOf(path), AllOf(HasSubstr("NovAtel-pose-lidar-time.txt"),
                                   HasSubstr("no header line naming the columns")));
}

TEST(AsciiTrajectoryTest, BadLinesAreNamed) {
  const std::string header = "GPSTime Latitude Longitude H-Ell Roll Pitch Heading\n";
  EXPECT_THAT(ErrorOf(WriteText("no_heading.txt",
                                "GPSTime Latitude Longitude H-Ell Roll Pitch\n1 2 3 4 5 6\n")),
              AllOf(HasSubstr("no_heading.txt"), HasSubstr("line 1"), HasSubstr("'Heading'")));
  EXPECT_THAT(
      ErrorOf(WriteText("bad_value.txt", header + "1 41 -8 100 0 0 0\n2 41 -8 abc 0 0 0\n")),
      AllOf(HasSubstr("line 3"), HasSubstr("'H-Ell' value 'abc'")));
  EXPECT_THAT(ErrorOf(WriteText("short.txt", header + "1 41 -8 100 0 0\n")),
              AllOf(HasSubstr("line 2"), HasSubstr("only 6 values")));
  EXPECT_THAT(ErrorOf(WriteText("repeat.txt", header + "1 41 -8 100 0 0 0\n1 41 -8 100 0 0 0\n")),
              AllOf(HasSubstr("line 3"), HasSubstr("strictly increase")));
  EXPECT_THAT(ErrorOf(WriteText("radians.txt", header + "1 41 -800 100 0 0 0\n")),
              HasSubstr("outside the range of degrees"));
  EXPECT_THAT(ErrorOf(WriteText("empty.txt", header)), HasSubstr("no trajectory records"));
  EXPECT_THAT(ErrorOf(WriteText("headless.txt", "1 41 -8 100 0 0 0\n")),
              AllOf(HasSubstr("line 1"), HasSubstr("data before a header")));
  EXPECT_THAT(ErrorOf("absent.txt"), HasSubstr("cannot open"));
}

}  // namespace
}  // namespace boresight

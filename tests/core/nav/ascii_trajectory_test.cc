#include "core/nav/ascii_trajectory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "core/geometry/crs.h"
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

// The column map: the leeward SBET written in four layouts (degrees with GPS seconds of week;
// radians with Unix time, tab separated; GPS week + seconds with UTM easting/northing and a
// header; UTC seconds of week, comma separated) reads back to the same trajectory.
TEST(AsciiColumnMapTest, ReadsEveryLayoutToTheSameTrajectory) {
  const std::vector<NavRecord> sbet =
      ReadSbet(std::string(BORESIGHT_REAL_DATA_DIR) + "/leeward-aerial/sbet.out");
  const double week = 2100, leap = 18;
  const Crs utm = Crs::FromEpsg(32611);
  struct Layout {
    std::string name;
    AsciiColumnMap map;
  };
  std::vector<Layout> layouts(4);
  for (int k = 0; k < 4; ++k) {
    Layout& l = layouts[static_cast<std::size_t>(k)];
    l.name = "layout" + std::to_string(k) + ".txt";
    std::FILE* f = std::fopen(l.name.c_str(), "w");
    AsciiColumnMap& m = l.map;
    m.roll = 5;
    m.pitch = 6;
    m.heading = 7;
    m.height = 4;
    if (k == 2) {
      std::fprintf(f, "Week SOW Northing Easting H Roll Pitch Heading\n(wk) (s) (m) (m)\n");
      m.skip_lines = 2;
      m.time_type = AsciiColumnMap::TimeType::kGpsWeekSeconds;
      m.week = 1;
      m.time = 2;
      m.northing = 3;
      m.easting = 8;
      m.height = 4;
      m.epsg = 32611;
    } else {
      m.time = 1;
      m.latitude = 3;
      m.longitude = 2;
    }
    if (k == 1) {
      m.radians = true;
      m.time_type = AsciiColumnMap::TimeType::kUnix;
    }
    if (k == 3) m.time_type = AsciiColumnMap::TimeType::kUtcSecondsOfWeek;
    for (const NavRecord& r : sbet) {
      const double lat = RadToDeg(r.position.latitude_rad),
                   lon = RadToDeg(r.position.longitude_rad);
      const double roll = RadToDeg(r.roll_rad), pitch = RadToDeg(r.pitch_rad),
                   heading = RadToDeg(r.heading_rad);
      switch (k) {
        case 0:
          std::fprintf(f, "%.6f %.10f %.10f %.4f %.9f %.9f %.9f\n", r.time_gps_sow, lon, lat,
                       r.position.height_m, roll, pitch, heading);
          break;
        case 1:
          std::fprintf(f, "%.6f\t%.12f\t%.12f\t%.4f\t%.11f\t%.11f\t%.11f\n",
                       r.time_gps_sow + week * 604800 + 315964800 - leap, r.position.longitude_rad,
                       r.position.latitude_rad, r.position.height_m, r.roll_rad, r.pitch_rad,
                       r.heading_rad);
          break;
        case 2: {
          const Eigen::Vector3d en = utm.FromGeodetic(r.position);
          std::fprintf(f, "%.0f %.6f %.4f %.4f %.9f %.9f %.9f %.4f\n", week, r.time_gps_sow, en.y(),
                       en.z(), roll, pitch, heading, en.x());
          break;
        }
        case 3:
          std::fprintf(f, "%.6f,%.10f,%.10f,%.4f,%.9f,%.9f,%.9f\n", r.time_gps_sow - leap, lon, lat,
                       r.position.height_m, roll, pitch, heading);
          break;
      }
    }
    std::fclose(f);
  }
  for (const Layout& l : layouts) {
    SCOPED_TRACE(l.name);
    ASSERT_EQ(l.map.Problem(), "");
    const std::vector<NavRecord> records = ReadAsciiTrajectory(l.name, l.map);
    ASSERT_EQ(records.size(), sbet.size());
    for (std::size_t i = 0; i < sbet.size(); i += 7) {
      EXPECT_NEAR(records[i].time_gps_sow, sbet[i].time_gps_sow, 2e-6);
      // 1e-10 deg ~ 1 cm; the UTM layout's 0.1 mm easting/northing.
      EXPECT_NEAR(records[i].position.latitude_rad, sbet[i].position.latitude_rad, 2e-9);
      EXPECT_NEAR(records[i].position.longitude_rad, sbet[i].position.longitude_rad, 2e-9);
      EXPECT_NEAR(records[i].position.height_m, sbet[i].position.height_m, 1e-4);
      EXPECT_NEAR(records[i].roll_rad, sbet[i].roll_rad, 1e-10);
      EXPECT_NEAR(records[i].pitch_rad, sbet[i].pitch_rad, 1e-10);
      EXPECT_NEAR(WrapAngleRad(records[i].heading_rad - sbet[i].heading_rad), 0.0, 1e-10);
    }
  }
}

TEST(AsciiColumnMapTest, BadMapsAndFilesAreClearErrors) {
  AsciiColumnMap map;
  EXPECT_EQ(map.Problem(), "no time column");
  map.time = 1;
  map.latitude = 2;
  map.longitude = 3;
  map.height = 4;
  map.roll = 5;
  map.pitch = 6;
  map.heading = 7;
  EXPECT_EQ(map.Problem(), "");
  map.easting = 8;
  EXPECT_THAT(map.Problem(), HasSubstr("latitude and longitude, or easting and northing"));
  map.easting = 0;
  map.time_type = AsciiColumnMap::TimeType::kGpsWeekSeconds;
  EXPECT_THAT(map.Problem(), HasSubstr("week column"));
  map.time_type = AsciiColumnMap::TimeType::kGpsSecondsOfWeek;
  auto error = [&](const std::string& name, const std::string& text) {
    try {
      ReadAsciiTrajectory(WriteText(name, text), map);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error("short.txt", "1 37 -119 100 0 0 10\n2 37 -119 100 0 0\n"),
              AllOf(HasSubstr("short.txt"), HasSubstr("line 2"), HasSubstr("no heading")));
  EXPECT_THAT(error("text.txt", "Time Lat Lon H R P Y\n1 37 -119 100 0 0 10\n"),
              AllOf(HasSubstr("line 1"), HasSubstr("time (column 1) 'Time'")));
  EXPECT_THAT(error("back.txt", "2 37 -119 100 0 0 10\n1 37 -119 100 0 0 10\n"),
              AllOf(HasSubstr("line 2"), HasSubstr("strictly increase")));
  EXPECT_THAT(error("empty.txt", "# nothing\n"), HasSubstr("no trajectory records"));
  map.radians = true;  // degrees read as radians: latitude 37 rad is impossible
  EXPECT_THAT(error("units.txt", "1 37 -119 100 0 0 10\n"), HasSubstr("out of range"));
}

// The Inertial Explorer preset: the export wizard's header block (with a base-station line
// naming Lat, Lon and Height, which is no column header), the profile's column line, its unit
// line, then records; the UTCTime column converted with the leap seconds.
TEST(AsciiPresetTest, InertialExplorerExportWithItsHeaderBlock) {
  const std::vector<NavRecord> sbet =
      ReadSbet(std::string(BORESIGHT_REAL_DATA_DIR) + "/leeward-aerial/sbet.out");
  {
    std::FILE* f = std::fopen("leeward_ie.txt", "w");
    std::fprintf(f,
                 "Project:     leeward\nProgram:     Inertial Explorer\nProfile:     lidar\n"
                 "Source:      Smoothed TC Combined\nDatum:       WGS84, (processing datum)\n"
                 "Master 1:    Name BASE, Lat 37.7 Lon -119.0 Height 2000.0 m\n"
                 "UTC Offset:  18\n\n");
    std::fprintf(f,
                 "  UTCTime  Latitude  Longitude  H-Ell  Roll  Pitch  Heading  VNorth  VEast  "
                 "VUp  SDHeight\n");
    std::fprintf(f,
                 "    (sec)  (deg)  (deg)  (m)  (deg)  (deg)  (deg)  (m/s)  (m/s)  (m/s)  (m)\n");
    for (const NavRecord& r : sbet) {
      std::fprintf(f, "%.6f %.10f %.10f %.4f %.9f %.9f %.9f %.4f %.4f %.4f 0.03\n",
                   r.time_gps_sow - 18.0, RadToDeg(r.position.latitude_rad),
                   RadToDeg(r.position.longitude_rad), r.position.height_m, RadToDeg(r.roll_rad),
                   RadToDeg(r.pitch_rad), RadToDeg(r.heading_rad), r.velocity_ned_mps.x(),
                   r.velocity_ned_mps.y(), -r.velocity_ned_mps.z());
    }
    std::fclose(f);
  }
  AsciiColumnMap map;
  ASSERT_TRUE(AsciiColumnMap::FromPreset("inertial-explorer", &map));
  map.leap_seconds = 18;  // the time type stays gps-sow: the "UTCTime" header says UTC
  ASSERT_EQ(map.Problem(), "");
  const std::vector<NavRecord> records = ReadAsciiTrajectory("leeward_ie.txt", map);
  ASSERT_EQ(records.size(), sbet.size());
  for (std::size_t i = 0; i < sbet.size(); i += 5) {
    EXPECT_NEAR(records[i].time_gps_sow, sbet[i].time_gps_sow, 1e-6);
    EXPECT_NEAR(records[i].position.latitude_rad, sbet[i].position.latitude_rad, 1e-11);
    EXPECT_NEAR(records[i].heading_rad, sbet[i].heading_rad, 1e-10);
    EXPECT_LT((records[i].velocity_ned_mps - sbet[i].velocity_ned_mps).norm(), 1e-3);
  }
  map.time_type = AsciiColumnMap::TimeType::kGpsWeekSeconds;
  EXPECT_THAT(map.Problem(), HasSubstr("by the header's names"));
  EXPECT_FALSE(AsciiColumnMap::FromPreset("terrasolid", &map));
}

// The POSPac preset refuses a file whose column line is laid out otherwise, naming the column,
// and reads a file without the header block (the records alone).
TEST(AsciiPresetTest, PospacLayoutIsChecked) {
  AsciiColumnMap map;
  ASSERT_TRUE(AsciiColumnMap::FromPreset("pospac-export", &map));
  ASSERT_EQ(map.Problem(), "");
  const std::string record =
      "1000.0 0 0 0 0 41.25 -8.5 100.0 1.0 2.0 30.0 0.5 4.0 0.1 0 0 0 0 0 0\n"
      "1000.5 0 0 0 0 41.25 -8.5 100.0 1.0 2.0 30.0 0.5 4.0 0.1 0 0 0 0 0 0\n";
  const std::string swapped =
      " POS Export Utility\n TIME, DISTANCE, EASTING, NORTHING, ELLIPSOID HEIGHT, LONGITUDE, "
      "LATITUDE, ELLIPSOID HEIGHT, ROLL, PITCH, HEADING, EAST VELOCITY, NORTH VELOCITY, UP "
      "VELOCITY\n";
  try {
    ReadAsciiTrajectory(WriteText("swapped.txt", swapped + record), map);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("swapped.txt"), HasSubstr("line 2"),
                                HasSubstr("not the pospac-export layout"),
                                HasSubstr("column 6 is 'LONGITUDE', expected 'LATITUDE'")));
  }
  const std::vector<NavRecord> r = ReadAsciiTrajectory(WriteText("bare.txt", record), map);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(RadToDeg(r[0].position.latitude_rad), 41.25, 1e-12);
  EXPECT_NEAR(RadToDeg(r[0].heading_rad), 30.0, 1e-12);
  EXPECT_NEAR(r[0].velocity_ned_mps.x(), 4.0, 1e-12);   // north
  EXPECT_NEAR(r[0].velocity_ned_mps.y(), 0.5, 1e-12);   // east
  EXPECT_NEAR(r[0].velocity_ned_mps.z(), -0.1, 1e-12);  // down
  // After the first record, a line that is no record is an error, not header.
  try {
    ReadAsciiTrajectory(WriteText("late.txt", record + "end of file\n"), map);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("late.txt"), HasSubstr("line 3")));
  }
}

}  // namespace
}  // namespace boresight

// LAS strips as a flight's LiDAR source (lidar.format: las): the real leeward-aerial strips
// through a manifest, the inverse georeferencing against upstream's known answer, the time
// types, the CRS sources and the bad inputs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/flight/flight.h"
#include "core/flight/las_lidar_reader.h"
#include "core/flight/las_reader.h"
#include "core/flight/las_writer.h"
#include "core/geometry/crs.h"
#include "core/nav/sbet.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

const std::string kLeeward = std::string(BORESIGHT_REAL_DATA_DIR) + "/leeward-aerial/";
// Upstream's known body-frame coordinates of the first point (leeward src/measurement.rs),
// with the SBET's platform heading as yaw (see las_reader_test.cc).
const Eigen::Vector3d kUpstreamBody(-405.710, 1780.085, 4287.566);

template <typename T>
void Put(std::string* bytes, std::size_t offset, T value) {
  std::memcpy(bytes->data() + offset, &value, sizeof(T));
}

std::string WriteBytes(const std::string& name, const std::string& bytes) {
  std::ofstream(name, std::ios::binary).write(bytes.data(), static_cast<long>(bytes.size()));
  return fs::absolute(name).string();
}

// A manifest of LAS strips over the leeward SBET.
std::string WriteManifest(const std::string& name, const std::vector<std::string>& strips,
                          const std::string& extra_lidar = "",
                          const std::string& production = "{}") {
  std::string text = "boresight_flight: 1\nname: leeward\nlidar:\n  format: las\n";
  if (strips.size() == 1) {
    text += "  path: " + strips[0] + "\n";
  } else {
    text += "  paths:\n";
    for (const std::string& s : strips) text += "    - " + s + "\n";
  }
  text += extra_lidar;
  text += "trajectory:\n  path: " + kLeeward + "sbet.out\n  format: sbet\n";
  text += "production_body_from_lidar: " + production + "\n";
  std::ofstream(name) << text;
  return fs::absolute(name).string();
}

LoadFlightOptions FarRanges() {
  LoadFlightOptions options;
  options.max_range_m = 10000.0;  // the survey flew at 4.3 km above ground
  return options;
}

std::string LoadError(const std::string& manifest) {
  try {
    LoadFlight(manifest, FarRanges());
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

// Undoes the SBET's wander angle, turning a body-frame point (true heading) into leeward's
// platform-heading body frame: about the down axis, by -wander (las_reader_test.cc explains).
Eigen::Vector3d ToUpstreamConvention(const Flight& flight, const LidarPoint& p,
                                     const Eigen::Vector3d& body) {
  const Trajectory& trajectory = flight.trajectory;
  const double wander = trajectory.record(trajectory.IntervalAt(p.time_gps_sow)).wander_rad;
  const Eigen::Vector3d down =
      trajectory.LocalFromBodyAt(p.time_gps_sow).rotation.transpose() * Eigen::Vector3d(0, 0, -1);
  return Eigen::AngleAxisd(-wander, down) * body;
}

// Both real strips, each through a manifest: the first point comes back at upstream's known
// body-frame coordinates (production extrinsics zero: sensor frame = body frame).
TEST(LasFlightTest, LeewardStripsLoadThroughAManifestWithUpstreamsBodyFrame) {
  for (const std::string file : {"points.las", "points_ecef.las"}) {
    SCOPED_TRACE(file);
    const Flight flight =
        LoadFlight(WriteManifest("leeward_" + file + ".yaml", {kLeeward + file}), FarRanges());
    ASSERT_EQ(flight.points.size(), 1325u);
    EXPECT_EQ(flight.manifest.lidar.model, "other");
    // The points are time-sorted by the load; the file's first record is at 400825.80571932.
    const LidarPoint* first = nullptr;
    for (const LidarPoint& p : flight.points) {
      if (p.time_gps_sow == 400825.80571932) first = &p;
    }
    ASSERT_NE(first, nullptr);
    const Eigen::Vector3d body = first->point_in_lidar_m.cast<double>();
    const Eigen::Vector3d upstream = ToUpstreamConvention(flight, *first, body);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(upstream[a], kUpstreamBody[a], 1e-3 * std::abs(kUpstreamBody[a])) << a;
    }
    EXPECT_NEAR(body.norm(), 4660.0, 1e-2 * 4660.0);
    const std::string report = flight.stats.lidar.BriefReport();
    EXPECT_THAT(report, AllOf(HasSubstr("LAS (1 file"), HasSubstr("inverse georeferencing"),
                              HasSubstr("1325 points"), HasSubstr("scan angle")));
    std::printf("%s: %s\n", file.c_str(), report.c_str());

    // The LAS scan-angle field (integer degrees here) agrees with the across-track angle of
    // the recovered beams: within its rounding (0.29 deg rms for a uniform rounding error).
    std::unique_ptr<LidarReader> reader =
        OpenFlightLidarReader(flight.manifest, flight.trajectory, FarRanges());
    const auto* las = dynamic_cast<const LasLidarReader*>(reader.get());
    ASSERT_NE(las, nullptr);
    LidarPoints batch;
    while (reader->ReadBatch(&batch)) {
    }
    const InverseGeoreferencingStats& g = las->georeferencing();
    EXPECT_EQ(g.points, 1325u);
    EXPECT_GT(g.scan_angle_points, 1300u);  // rank 0 carries no information
    EXPECT_LT(g.scan_angle_rms_difference_deg, 0.4);
    EXPECT_LT(std::abs(g.scan_angle_mean_difference_deg), 0.15);
    EXPECT_NEAR(g.mean_range_m, 4661.5, 1.0);
    EXPECT_NEAR(reader->stats().first_time_gps_sow, 400825.105690, 1e-6);
    EXPECT_NEAR(reader->stats().last_time_gps_sow, 400825.899465, 1e-6);
  }
}

// The production extrinsics are applied: with config.toml's mounting (roll and pitch -1.54
// rad) the sensor-frame point is R_body_from_lidar^T times the body-frame point, same range.
TEST(LasFlightTest, ProductionExtrinsicsTakePointsToTheSensorFrame) {
  const Flight body =
      LoadFlight(WriteManifest("leeward_body.yaml", {kLeeward + "points.las"}), FarRanges());
  Extrinsics mounting;
  mounting.roll_deg = RadToDeg(-1.54);
  mounting.pitch_deg = RadToDeg(-1.54);
  mounting.x_m = 0.1;
  char production[160];
  std::snprintf(production, sizeof(production), "{roll_deg: %.17g, pitch_deg: %.17g, x_m: 0.1}",
                mounting.roll_deg, mounting.pitch_deg);
  const Flight sensor = LoadFlight(
      WriteManifest("leeward_sensor.yaml", {kLeeward + "points.las"}, "", production), FarRanges());
  EXPECT_NEAR(sensor.manifest.initial_body_from_lidar.roll_deg, mounting.roll_deg, 1e-12);
  ASSERT_EQ(sensor.points.size(), body.points.size());
  const Rigid3d body_from_lidar = mounting.ToBodyFromLidar();
  for (std::size_t i = 0; i < body.points.size(); i += 97) {
    ASSERT_EQ(sensor.points[i].time_gps_sow, body.points[i].time_gps_sow);
    const Eigen::Vector3d expected =
        body_from_lidar.Inverse() * body.points[i].point_in_lidar_m.cast<double>();
    EXPECT_LT((sensor.points[i].point_in_lidar_m.cast<double>() - expected).norm(), 2e-3);
  }
}

// Two strips (given in reverse time order) make one flight; adjusted standard GPS time
// (global encoding bit 0) gives the same points as week seconds.
TEST(LasFlightTest, SeveralStripsAndAdjustedStandardTime) {
  std::string data = ReadWholeFile(kLeeward + "points.las");
  const double week = 2100;  // any week: the trajectory has seconds of week only
  Put<std::uint16_t>(&data, 6, 1);
  for (std::size_t i = 0; i < 1325; ++i) {
    double t;
    std::memcpy(&t, data.data() + 653 + 34 * i + 20, 8);
    Put<double>(&data, 653 + 34 * i + 20, week * 604800.0 + t - 1e9);
  }
  const std::string adjusted = WriteBytes("adjusted.las", data);
  const Flight two =
      LoadFlight(WriteManifest("two.yaml", {adjusted, kLeeward + "points_ecef.las"}), FarRanges());
  EXPECT_EQ(two.points.size(), 2650u);
  EXPECT_EQ(two.manifest.lidar.paths.size(), 2u);
  const Flight one = LoadFlight(WriteManifest("one.yaml", {kLeeward + "points.las"}), FarRanges());
  // Each point twice (once per strip, 1 cm apart at most: the files' resolution).
  for (std::size_t i = 0; i < one.points.size(); i += 50) {
    EXPECT_NEAR(two.points[2 * i].time_gps_sow, one.points[i].time_gps_sow, 1e-6);
    EXPECT_LT((two.points[2 * i].point_in_lidar_m - one.points[i].point_in_lidar_m).norm(), 0.02);
  }
  // Bit 0 cleared on those times: a time type mismatch.
  Put<std::uint16_t>(&data, 6, 0);
  EXPECT_THAT(LoadError(WriteManifest("mismatch1.yaml", {WriteBytes("mismatch1.las", data)})),
              AllOf(HasSubstr("mismatch1.las"), HasSubstr("time type mismatch"),
                    HasSubstr("outside 0..604800")));
}

// A file without CRS needs lidar.crs; the manifest's crs must agree with a file's own.
TEST(LasFlightTest, CrsFromTheManifestWhenTheFileHasNone) {
  std::string data = ReadWholeFile(kLeeward + "points.las");
  for (std::size_t at = data.find("LASF_Projection"); at != std::string::npos && at < 653;
       at = data.find("LASF_Projection", at + 1)) {
    data[at] = 'X';  // no longer a projection VLR
  }
  const std::string bare = WriteBytes("no_crs.las", data);
  EXPECT_THAT(LoadError(WriteManifest("no_crs.yaml", {bare})),
              AllOf(HasSubstr("no_crs.las"), HasSubstr("no coordinate reference system"),
                    HasSubstr("lidar.crs")));
  const Flight flight =
      LoadFlight(WriteManifest("with_crs.yaml", {bare}, "  crs: EPSG:32611\n"), FarRanges());
  const Flight reference =
      LoadFlight(WriteManifest("reference.yaml", {kLeeward + "points.las"}), FarRanges());
  ASSERT_EQ(flight.points.size(), reference.points.size());
  EXPECT_EQ(flight.points[7].point_in_lidar_m, reference.points[7].point_in_lidar_m);
  EXPECT_THAT(
      LoadError(WriteManifest("conflict.yaml", {kLeeward + "points.las"}, "  crs: EPSG:32610\n")),
      AllOf(HasSubstr("points.las"), HasSubstr("EPSG:32611"), HasSubstr("EPSG:32610")));
  EXPECT_THAT(LoadError(WriteManifest("bad_crs.yaml", {bare}, "  crs: EPSG:26911\n")),
              AllOf(HasSubstr("bad_crs.yaml"), HasSubstr("lidar.crs"), HasSubstr("not supported")));
}

TEST(LasFlightTest, BadInputsAreClearErrors) {
  const std::string original = ReadWholeFile(kLeeward + "points.las");
  auto patched = [&](const std::string& name, auto patch) {
    std::string data = original;
    patch(&data);
    return WriteManifest(name + ".yaml", {WriteBytes(name + ".las", data)});
  };
  // The header announces fewer points than the file holds.
  EXPECT_THAT(LoadError(patched("count", [](std::string* d) { Put<std::uint32_t>(d, 107, 1324); })),
              AllOf(HasSubstr("count.las"), HasSubstr("wrong point count"),
                    HasSubstr("announces 1324 points")));
  EXPECT_THAT(LoadError(patched("cut", [](std::string* d) { d->resize(653 + 34 * 700 + 5); })),
              AllOf(HasSubstr("cut.las"), HasSubstr("truncated"), HasSubstr("holds 700")));
  // One point 4 s after the 1 s trajectory.
  EXPECT_THAT(LoadError(patched(
                  "late", [](std::string* d) { Put<double>(d, 653 + 34 * 500 + 20, 400830.0); })),
              AllOf(HasSubstr("late.las"), HasSubstr("point 500"),
                    HasSubstr("outside the trajectory's span"), HasSubstr("sbet.out")));
  EXPECT_THAT(LoadError(patched("laz", [](std::string* d) { (*d)[104] |= '\x80'; })),
              AllOf(HasSubstr("laz.las"), HasSubstr("LAZ"), HasSubstr("laszip"),
                    HasSubstr("pdal translate")));
  // Week seconds labelled as adjusted standard GPS time.
  EXPECT_THAT(LoadError(patched("labelled", [](std::string* d) { Put<std::uint16_t>(d, 6, 1); })),
              AllOf(HasSubstr("labelled.las"), HasSubstr("time type mismatch with the trajectory"),
                    HasSubstr("fix bit 0")));
  // NAD83 / UTM zone 11N in the GeoTIFF keys: ProjectedCSTypeGeoKey (3072) = 26911.
  EXPECT_THAT(LoadError(patched("nad83",
                                [](std::string* d) {
                                  const std::string key("\x00\x0c\x00\x00\x01\x00\xff\x7f", 8);
                                  const std::size_t at = d->find(key);
                                  ASSERT_NE(at, std::string::npos);
                                  Put<std::uint16_t>(d, at + 6, 26911);
                                })),
              AllOf(HasSubstr("nad83.las"), HasSubstr("unsupported coordinate reference system"),
                    HasSubstr("EPSG:26911")));
  // Point format 2 has no GPS time.
  EXPECT_THAT(LoadError(patched("no_time", [](std::string* d) { (*d)[104] = 2; })),
              AllOf(HasSubstr("no_time.las"), HasSubstr("no GPS time")));
}

// The manifest's own checks for the las keys.
TEST(LasFlightTest, ManifestKeys) {
  std::ofstream("pcap_with_crs.yaml")
      << "boresight_flight: 1\nlidar:\n  path: " << kLeeward
      << "points.las\n  format: velodyne-pcap\n  crs: EPSG:32611\ntrajectory:\n  path: " << kLeeward
      << "sbet.out\n  format: sbet\n";
  try {
    LoadFlightManifest("pcap_with_crs.yaml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("lidar.crs"), HasSubstr("only for lidar.format: las")));
  }
  std::ofstream("las_without_production.yaml")
      << "boresight_flight: 1\nlidar:\n  path: " << kLeeward
      << "points.las\n  format: las\ntrajectory:\n  path: " << kLeeward
      << "sbet.out\n  format: sbet\n";
  try {
    LoadFlightManifest("las_without_production.yaml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("production_body_from_lidar"), HasSubstr("missing")));
  }
  // Save and load keep the strips, the crs and the production values.
  FlightManifest m = LoadFlightManifest(
      WriteManifest("save_source.yaml", {kLeeward + "points.las", kLeeward + "points_ecef.las"},
                    "  crs: EPSG:32611\n", "{yaw_deg: 1.5, lidar_time_offset_s: 0.002}"));
  SaveFlightManifest(m, "saved.yaml");
  const FlightManifest back = LoadFlightManifest("saved.yaml");
  EXPECT_EQ(back.lidar.paths, m.lidar.paths);
  EXPECT_EQ(back.lidar.crs, "EPSG:32611");
  EXPECT_EQ(back.production_body_from_lidar.yaw_deg, 1.5);
  EXPECT_EQ(back.production_lidar_time_offset_s, 0.002);
  EXPECT_EQ(back.lidar_time_offset_s, 0.002);
}

// The surveyor's set: LAS strips + the trajectory as an ASCII export read by a column map
// (UTC seconds of week, radians, one header line, comma separated) give the same flight as
// with the SBET.
TEST(LasFlightTest, AsciiTrajectoryByColumnMap) {
  const std::vector<NavRecord> sbet = ReadSbet(kLeeward + "sbet.out");
  {
    std::FILE* f = std::fopen("leeward_export.csv", "w");
    std::fprintf(f, "UTC,lat_rad,lon_rad,h,roll,pitch,heading\n");
    for (const NavRecord& r : sbet) {
      std::fprintf(f, "%.6f,%.12f,%.12f,%.4f,%.11f,%.11f,%.11f\n", r.time_gps_sow - 18.0,
                   r.position.latitude_rad, r.position.longitude_rad, r.position.height_m,
                   r.roll_rad, r.pitch_rad, r.heading_rad);
    }
    std::fclose(f);
  }
  std::ofstream("ascii_flight.yaml")
      << "boresight_flight: 1\nlidar:\n  path: " << kLeeward
      << "points.las\n  format: las\ntrajectory:\n  path: " << fs::absolute("leeward_export.csv")
      << "\n  format: ascii\n  columns: {time: 1, latitude: 2, longitude: 3, height: 4, roll: 5, "
         "pitch: 6, heading: 7}\n  time_type: utc-sow\n  angle_units: rad\n  skip_lines: 1\n"
         "time: {leap_seconds: 18}\nproduction_body_from_lidar: {}\n";
  const Flight ascii = LoadFlight("ascii_flight.yaml", FarRanges());
  const Flight reference =
      LoadFlight(WriteManifest("sbet_flight.yaml", {kLeeward + "points.las"}), FarRanges());
  EXPECT_EQ(ascii.trajectory.size(), sbet.size());
  ASSERT_EQ(ascii.points.size(), reference.points.size());
  for (std::size_t i = 0; i < ascii.points.size(); i += 50) {
    EXPECT_EQ(ascii.points[i].time_gps_sow, reference.points[i].time_gps_sow);
    // 1e-12 rad ~ 6 um of position, 1e-11 rad of attitude at 4.7 km: 0.05 mm.
    EXPECT_LT((ascii.points[i].point_in_lidar_m - reference.points[i].point_in_lidar_m).norm(),
              2e-3);
  }
  // Saved and loaded, the map stays.
  SaveFlightManifest(ascii.manifest, "ascii_saved.yaml");
  const FlightManifest back = LoadFlightManifest("ascii_saved.yaml");
  EXPECT_EQ(back.trajectory.ascii.time, 1);
  EXPECT_EQ(back.trajectory.ascii.heading, 7);
  EXPECT_TRUE(back.trajectory.ascii.radians);
  EXPECT_EQ(back.trajectory.ascii.skip_lines, 1);
  EXPECT_EQ(back.trajectory.ascii.time_type, AsciiColumnMap::TimeType::kUtcSecondsOfWeek);
  // A map that cannot work, and map keys on another format.
  std::ofstream("ascii_bad.yaml")
      << "boresight_flight: 1\nlidar:\n  path: " << kLeeward
      << "points.las\n  format: las\ntrajectory:\n  path: " << fs::absolute("leeward_export.csv")
      << "\n  format: ascii\n  columns: {time: 1, easting: 2, northing: 3, height: 4, roll: 5, "
         "pitch: 6, heading: 7}\nproduction_body_from_lidar: {}\n";
  EXPECT_THAT(
      LoadError("ascii_bad.yaml"),
      AllOf(HasSubstr("ascii_bad.yaml"), HasSubstr("trajectory.columns"), HasSubstr("UTM CRS")));
  std::ofstream("sbet_with_columns.yaml")
      << "boresight_flight: 1\nlidar:\n  path: " << kLeeward
      << "points.las\n  format: las\ntrajectory:\n  path: " << kLeeward
      << "sbet.out\n  format: sbet\n  skip_lines: 2\nproduction_body_from_lidar: {}\n";
  EXPECT_THAT(LoadError("sbet_with_columns.yaml"),
              AllOf(HasSubstr("trajectory.skip_lines"), HasSubstr("only for trajectory.format")));
}

// The same set with the trajectory as POSPac's text export, by the named preset: the header
// block is skipped, the columns are POSPac's, and the velocities are read.
TEST(LasFlightTest, PospacExportPreset) {
  const std::vector<NavRecord> sbet = ReadSbet(kLeeward + "sbet.out");
  const Crs utm = Crs::FromEpsg(32611);
  {
    std::FILE* f = std::fopen("leeward_pospac.txt", "w");
    std::fprintf(f,
                 "*******************************\n POS Export Utility\n"
                 "*******************************\n\n Parameter setup:\n"
                 "   Event time shift: 0.000000 sec\n Mission Start Time:\n"
                 "   Date of Mission: 2016-03-02\n Mapping frame datum: WGS84 ; Mapping frame "
                 "projection : UTM;\n central meridian = -117.000000 deg;\n"
                 " Lever arm values: lx = 0.0000 m, ly = 0.0000 m, lz = 0.0000 m.\n"
                 " TIME, DISTANCE, EASTING, NORTHING, ELLIPSOID HEIGHT, LATITUDE, LONGITUDE, "
                 "ELLIPSOID HEIGHT, ROLL, PITCH, HEADING, EAST VELOCITY, NORTH VELOCITY, UP "
                 "VELOCITY, EAST SD, NORTH SD, HEIGHT SD, ROLL SD, PITCH SD, HEADING SD\n\n"
                 "  (time in Sec, distance in Meters, position in Meters, lat, long in Degrees, "
                 "orientation angles and SD in Degrees, velocity in Meter/Sec)\n\n");
    double distance = 0.0;
    for (std::size_t i = 0; i < sbet.size(); ++i) {
      const NavRecord& r = sbet[i];
      const Eigen::Vector3d en = utm.FromGeodetic(r.position);
      if (i > 0) distance += (en - utm.FromGeodetic(sbet[i - 1].position)).head<2>().norm();
      std::fprintf(f,
                   "%12.6f %10.3f %12.3f %12.3f %9.3f %14.10f %15.10f %9.4f %12.9f %12.9f "
                   "%13.9f %8.4f %8.4f %8.4f 0.020 0.020 0.030 0.005 0.005 0.010\n",
                   r.time_gps_sow, distance, en.x(), en.y(), r.position.height_m,
                   RadToDeg(r.position.latitude_rad), RadToDeg(r.position.longitude_rad),
                   r.position.height_m, RadToDeg(r.roll_rad), RadToDeg(r.pitch_rad),
                   RadToDeg(r.heading_rad), r.velocity_ned_mps.y(), r.velocity_ned_mps.x(),
                   -r.velocity_ned_mps.z());
    }
    std::fclose(f);
  }
  auto manifest = [](const std::string& name, const std::string& trajectory_keys) {
    std::ofstream(name) << "boresight_flight: 1\nlidar:\n  path: " << kLeeward
                        << "points.las\n  format: las\ntrajectory:\n  path: "
                        << fs::absolute("leeward_pospac.txt") << "\n  format: ascii\n"
                        << trajectory_keys << "production_body_from_lidar: {}\n";
    return name;
  };
  const Flight pospac =
      LoadFlight(manifest("pospac_flight.yaml", "  preset: pospac-export\n"), FarRanges());
  const Flight reference =
      LoadFlight(WriteManifest("sbet_flight.yaml", {kLeeward + "points.las"}), FarRanges());
  ASSERT_EQ(pospac.trajectory.size(), sbet.size());
  EXPECT_TRUE(pospac.trajectory.has_recorded_motion());  // the velocity columns
  for (std::size_t i = 0; i < sbet.size(); i += 11) {
    const NavRecord& r = pospac.trajectory.records()[i];
    EXPECT_NEAR(r.time_gps_sow, sbet[i].time_gps_sow, 1e-6);
    EXPECT_LT((r.velocity_ned_mps - sbet[i].velocity_ned_mps).norm(), 1e-3);
  }
  ASSERT_EQ(pospac.points.size(), reference.points.size());
  for (std::size_t i = 0; i < pospac.points.size(); i += 50) {
    EXPECT_EQ(pospac.points[i].time_gps_sow, reference.points[i].time_gps_sow);
    // 1e-10 deg of latitude ~ 11 um, 1e-9 deg of attitude at 4.7 km: 0.08 mm.
    EXPECT_LT((pospac.points[i].point_in_lidar_m - reference.points[i].point_in_lidar_m).norm(),
              2e-3);
  }
  // Saved and loaded, the preset stays.
  SaveFlightManifest(pospac.manifest, "pospac_saved.yaml");
  const FlightManifest back = LoadFlightManifest("pospac_saved.yaml");
  EXPECT_EQ(back.trajectory.ascii.preset, "pospac-export");
  EXPECT_EQ(back.trajectory.ascii.latitude, 6);
  EXPECT_TRUE(back.trajectory.ascii.skip_header_lines);
  EXPECT_FALSE(back.trajectory.ascii.expected_names.empty());  // the column-line check too
  // An unknown preset, and columns beside the name-matched preset, are refused by key.
  EXPECT_THAT(LoadError(manifest("pospac_typo.yaml", "  preset: pospac\n")),
              AllOf(HasSubstr("trajectory.preset"), HasSubstr("'pospac' is not one of")));
  EXPECT_THAT(
      LoadError(manifest("ie_columns.yaml", "  preset: inertial-explorer\n  columns: {time: 1}\n")),
      AllOf(HasSubstr("trajectory.columns"), HasSubstr("header line")));
}

}  // namespace
}  // namespace boresight

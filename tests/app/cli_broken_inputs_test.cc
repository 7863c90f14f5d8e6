// A corpus of broken inputs to `boresight calibrate`: broken copies of a short simulated flight
// (pcap + SBET) and of the real sample recordings (LAS strips, ASCII trajectories, PCD sweeps,
// a ROS bag). Each must end within 10 s with exit 1 and a message that names the broken file
// and its problem, and write nothing (the previous calibration.yaml stays as it was, no report,
// no temporary file).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "tests/app/cli_run.h"

namespace {

using boresight::testing::CliRun;
using boresight::testing::RunCli;

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kReal = BORESIGHT_REAL_DATA_DIR;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Where a case builds its inputs, and the unbroken flight it starts from.
struct CaseFolder {
  fs::path dir;   // this case's own folder (its broken files and manifest)
  fs::path base;  // the simulated flight: lidar.pcap, trajectory.out (never modified)

  // A flight manifest in `dir`; paths relative to `dir` or absolute.
  std::string Manifest(const std::string& lidar, const std::string& trajectory,
                       const std::string& lidar_format = "velodyne-pcap",
                       const std::string& trajectory_format = "sbet",
                       const std::string& more = "") const {
    const fs::path path = dir / "flight.yaml";
    std::ofstream(path) << "boresight_flight: 1\nlidar:\n  path: " << lidar
                        << "\n  format: " << lidar_format << "\ntrajectory:\n  path: " << trajectory
                        << "\n  format: " << trajectory_format << "\n"
                        << more;
    return path.string();
  }
  std::string Pcap() const { return (base / "lidar.pcap").string(); }
  std::string Sbet() const { return (base / "trajectory.out").string(); }
  // The flight with the LiDAR replaced by `lidar_file` (written into dir).
  std::string WithLidar(const std::string& name, const std::string& bytes,
                        const std::string& more = "") const {
    WriteBytes(dir / name, bytes);
    return Manifest(name, Sbet(), "velodyne-pcap", "sbet", more);
  }
  // The flight with the trajectory replaced by `name` (written into dir).
  std::string WithSbet(const std::string& name, const std::string& bytes) const {
    WriteBytes(dir / name, bytes);
    return Manifest(Pcap(), name);
  }
  std::string WithManifestText(const std::string& text) const {
    const fs::path path = dir / "flight.yaml";
    std::ofstream(path) << text;
    return path.string();
  }
};

constexpr std::size_t kSbetRecordBytes = 17 * 8;
constexpr std::size_t kPcapHeaderBytes = 24;

double SbetValue(const std::string& sbet, std::size_t record, int field) {
  double v = 0.0;
  std::memcpy(&v, sbet.data() + record * kSbetRecordBytes + field * 8, 8);
  return v;
}
void SetSbetValue(std::string* sbet, std::size_t record, int field, double v) {
  std::memcpy(sbet->data() + record * kSbetRecordBytes + field * 8, &v, 8);
}

void SetU32(std::string* bytes, std::size_t at, std::uint32_t v) {
  std::memcpy(bytes->data() + at, &v, 4);
}

// A pcap with the same global header and `count` packets of `payload` bytes, UDP to `port`.
std::string ForeignPcap(const std::string& original, int count, int port) {
  std::string out = original.substr(0, kPcapHeaderBytes);
  for (int i = 0; i < count; ++i) {
    std::string frame(14 + 20 + 8 + 100, '\0');
    frame[12] = 0x08;  // IPv4
    frame[14] = 0x45;
    frame[14 + 9] = 17;  // UDP
    const std::uint16_t total = static_cast<std::uint16_t>(20 + 8 + 100);
    frame[14 + 2] = static_cast<char>(total >> 8);
    frame[14 + 3] = static_cast<char>(total & 0xff);
    frame[34 + 2] = static_cast<char>(port >> 8);
    frame[34 + 3] = static_cast<char>(port & 0xff);
    frame[34 + 5] = 108;
    std::string record(16, '\0');
    SetU32(&record, 0, 1700000000u + static_cast<std::uint32_t>(i));
    SetU32(&record, 8, static_cast<std::uint32_t>(frame.size()));
    SetU32(&record, 12, static_cast<std::uint32_t>(frame.size()));
    out += record + frame;
  }
  return out;
}

struct BrokenCase {
  std::string name;  // also the test's name
  // Builds the case's inputs in the folder and returns the command's arguments after
  // "calibrate" (the manifest and any options), without --out / --report.
  std::function<std::string(const CaseFolder&)> make;
  std::vector<std::string> expected;  // all in the message (the broken file's name first)
};

void PrintTo(const BrokenCase& c, std::ostream* os) { *os << c.name; }

std::vector<BrokenCase> Cases() {
  std::vector<BrokenCase> c;
  auto add = [&c](std::string name, std::function<std::string(const CaseFolder&)> make,
                  std::vector<std::string> expected) {
    c.push_back({std::move(name), std::move(make), std::move(expected)});
  };
  // --- the manifest ---
  add("manifest_empty", [](const CaseFolder& f) { return f.WithManifestText(""); },
      {"flight.yaml", "not a flight manifest"});
  add("manifest_binary_garbage",
      [](const CaseFolder& f) {
        return f.WithManifestText(std::string("\x89PNG\r\n\x1a\n\0\0", 10));
      },
      {"flight.yaml"});
  add("manifest_yaml_syntax",
      [](const CaseFolder& f) { return f.WithManifestText("boresight_flight: 1\nlidar: [\n"); },
      {"flight.yaml", "line"});
  add("manifest_alias_bomb",
      [](const CaseFolder& f) {
        std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
        for (int i = 1; i < 12; ++i) {
          text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
          for (int k = 0; k < 9; ++k)
            text += std::string(k ? ", " : "") + "*a" + std::to_string(i - 1);
          text += "]\n";
        }
        return f.WithManifestText("boresight_flight: 1\n" + text);
      },
      {"flight.yaml"});
  add("manifest_misspelt_key",
      [](const CaseFolder& f) {
        return f.Manifest(f.Pcap(), f.Sbet(), "velodyne-pcap", "sbet", "tme: {leap_seconds: 18}\n");
      },
      {"flight.yaml", "'tme'", "unknown key"});
  add("manifest_schema_version",
      [](const CaseFolder& f) {
        return f.WithManifestText("boresight_flight: 7\nlidar: {path: " + f.Pcap() +
                                  ", format: velodyne-pcap}\ntrajectory: {path: " + f.Sbet() +
                                  ", format: sbet}\n");
      },
      {"flight.yaml", "schema version 7"});
  add("manifest_no_lidar_path",
      [](const CaseFolder& f) {
        return f.WithManifestText(
            "boresight_flight: 1\nlidar: {format: velodyne-pcap}\n"
            "trajectory: {path: " +
            f.Sbet() + ", format: sbet}\n");
      },
      {"flight.yaml", "lidar.path", "missing"});
  add("manifest_unknown_lidar_format",
      [](const CaseFolder& f) { return f.Manifest(f.Pcap(), f.Sbet(), "velodyne-pcapng"); },
      {"flight.yaml", "lidar.format", "velodyne-pcapng"});
  add("manifest_unknown_trajectory_format",
      [](const CaseFolder& f) { return f.Manifest(f.Pcap(), f.Sbet(), "velodyne-pcap", "gpx"); },
      {"flight.yaml", "trajectory.format", "gpx"});
  add("manifest_missing_trajectory_file",
      [](const CaseFolder& f) { return f.Manifest(f.Pcap(), "nowhere.out"); },
      {"flight.yaml", "nowhere.out", "does not exist"});
  add("manifest_lidar_path_is_a_directory",
      [](const CaseFolder& f) {
        fs::create_directories(f.dir / "recording.pcap");
        return f.Manifest("recording.pcap", f.Sbet());
      },
      {"recording.pcap", "is a folder, not a file"});
  add("manifest_trajectory_symlink_loop",
      [](const CaseFolder& f) {
        fs::create_symlink(f.dir / "loop_b.out", f.dir / "loop_a.out");
        fs::create_symlink(f.dir / "loop_a.out", f.dir / "loop_b.out");
        return f.Manifest(f.Pcap(), "loop_a.out");
      },
      {"loop_a.out", "loop of symbolic links"});
  add("manifest_path_through_a_file",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "plain_file", "x");
        return f.Manifest(f.Pcap(), "plain_file/trajectory.out");
      },
      {"plain_file/trajectory.out", "does not exist"});
  add("manifest_is_a_directory",
      [](const CaseFolder& f) {
        fs::create_directories(f.dir / "folder.yaml");
        return (f.dir / "folder.yaml").string();
      },
      {"folder.yaml", "is a folder"});
  add("manifest_lever_arm_typo",
      [](const CaseFolder& f) {
        return f.Manifest(f.Pcap(), f.Sbet(), "velodyne-pcap", "sbet",
                          "initial_body_from_lidar: {roll_deg: 90, yaw_deg: 90, x_m: 1000000}\n");
      },
      {"flight.yaml", "x_m", "10 m"});
  add("manifest_angle_nan",
      [](const CaseFolder& f) {
        return f.Manifest(f.Pcap(), f.Sbet(), "velodyne-pcap", "sbet",
                          "initial_body_from_lidar: {roll_deg: .nan}\n");
      },
      {"flight.yaml", "roll_deg"});
  add("manifest_leap_seconds_in_minutes",
      [](const CaseFolder& f) {
        return f.Manifest(f.Pcap(), f.Sbet(), "velodyne-pcap", "sbet",
                          "time: {leap_seconds: 1080}\n");
      },
      {"flight.yaml", "time.leap_seconds", "1080"});
  // The LiDAR's own GPS fixes ($GPRMC) show the wrong time base before any work.
  add("manifest_leap_seconds_zero",
      [](const CaseFolder& f) {
        return f.Manifest(f.Pcap(), f.Sbet(), "velodyne-pcap", "sbet", "time: {leap_seconds: 0}\n");
      },
      {"lidar.pcap", "leap seconds", "the fixes say 18", "flight.yaml"});
  add("manifest_lidar_clock_an_hour_off",
      [](const CaseFolder& f) {
        return f.Manifest(f.Pcap(), f.Sbet(), "velodyne-pcap", "sbet",
                          "time: {lidar_time_offset_s: 3600}\n");
      },
      {"lidar.pcap", "wrong hour or time zone"});
  add("manifest_time_offset_infinite",
      [](const CaseFolder& f) {
        return f.Manifest(f.Pcap(), f.Sbet(), "velodyne-pcap", "sbet",
                          "time: {lidar_time_offset_s: .inf}\n");
      },
      {"flight.yaml", "lidar_time_offset_s"});
  add("manifest_origin_for_an_sbet",
      [](const CaseFolder& f) {
        return f.WithManifestText(
            "boresight_flight: 1\nlidar: {path: " + f.Pcap() +
            ", format: velodyne-pcap}\ntrajectory: {path: " + f.Sbet() +
            ", format: sbet, origin: {latitude_deg: 1, longitude_deg: 2, height_m: 3}}\n");
      },
      {"flight.yaml", "trajectory.origin"});
  add("manifest_wrong_model",
      [](const CaseFolder& f) {
        return f.WithManifestText("boresight_flight: 1\nlidar: {path: " + f.Pcap() +
                                  ", format: velodyne-pcap, model: HDL-64E}\n"
                                  "trajectory: {path: " +
                                  f.Sbet() + ", format: sbet}\n");
      },
      {"flight.yaml", "lidar.model", "HDL-64E"});
  // --- options ---
  add("options_nan",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "options.yaml", "planes:\n  distance_threshold_m: .nan\n");
        return f.Manifest(f.Pcap(), f.Sbet()) + " --options " + (f.dir / "options.yaml").string();
      },
      {"options.yaml", "distance_threshold_m"});
  add("options_unknown_key",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "options.yaml", "planes:\n  distanse_threshold_m: 0.05\n");
        return f.Manifest(f.Pcap(), f.Sbet()) + " --options " + (f.dir / "options.yaml").string();
      },
      {"options.yaml", "distanse_threshold_m"});
  add("options_negative_count",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "options.yaml", "planes:\n  max_iterations: -500\n");
        return f.Manifest(f.Pcap(), f.Sbet()) + " --options " + (f.dir / "options.yaml").string();
      },
      {"options.yaml", "max_iterations"});
  add("options_not_a_map",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "options.yaml", "- just\n- a list\n");
        return f.Manifest(f.Pcap(), f.Sbet()) + " --options " + (f.dir / "options.yaml").string();
      },
      {"options.yaml"});
  // --- the SBET ---
  add("sbet_empty", [](const CaseFolder& f) { return f.WithSbet("empty.out", ""); }, {"empty.out"});
  add("sbet_truncated_record",
      [](const CaseFolder& f) {
        const std::string s = ReadBytes(f.Sbet());
        return f.WithSbet("cut.out", s.substr(0, s.size() - 50));
      },
      {"cut.out", "136"});
  add("sbet_nan_latitude",
      [](const CaseFolder& f) {
        std::string s = ReadBytes(f.Sbet());
        SetSbetValue(&s, 10, 1, std::nan(""));
        return f.WithSbet("nan.out", s);
      },
      {"nan.out", "record 10"});
  add("sbet_reversed_times",
      [](const CaseFolder& f) {
        const std::string s = ReadBytes(f.Sbet());
        std::string r;
        for (std::size_t k = s.size() / kSbetRecordBytes; k-- > 0;) {
          r += s.substr(k * kSbetRecordBytes, kSbetRecordBytes);
        }
        return f.WithSbet("reversed.out", r);
      },
      {"reversed.out", "increase"});
  add("sbet_degrees_instead_of_radians",
      [](const CaseFolder& f) {
        std::string s = ReadBytes(f.Sbet());
        for (std::size_t k = 0; k < s.size() / kSbetRecordBytes; ++k) {
          SetSbetValue(&s, k, 1, SbetValue(s, k, 1) * 180.0 / M_PI);
          SetSbetValue(&s, k, 2, SbetValue(s, k, 2) * 180.0 / M_PI);
        }
        return f.WithSbet("degrees.out", s);
      },
      {"degrees.out", "latitude"});
  add("sbet_disjoint_time_span",
      [](const CaseFolder& f) {
        std::string s = ReadBytes(f.Sbet());
        for (std::size_t k = 0; k < s.size() / kSbetRecordBytes; ++k) {
          SetSbetValue(&s, k, 0, SbetValue(s, k, 0) + 20000.0);
        }
        return f.WithSbet("later.out", s);
      },
      {"later.out", "span"});
  add("sbet_one_record",
      [](const CaseFolder& f) {
        return f.WithSbet("one.out", ReadBytes(f.Sbet()).substr(0, kSbetRecordBytes));
      },
      {"one.out"});
  add("sbet_is_a_pcap",
      [](const CaseFolder& f) {
        return f.WithSbet("pcap.out", ReadBytes(f.Pcap()).substr(0, 1000));
      },
      {"pcap.out"});
  add("sbet_is_text",
      [](const CaseFolder& f) { return f.WithSbet("text.out", std::string(136 * 3, 'a')); },
      {"text.out"});
  // --- the pcap ---
  add("pcap_empty", [](const CaseFolder& f) { return f.WithLidar("empty.pcap", ""); },
      {"empty.pcap"});
  add("pcap_header_cut",
      [](const CaseFolder& f) {
        return f.WithLidar("header.pcap", ReadBytes(f.Pcap()).substr(0, 10));
      },
      {"header.pcap"});
  add("pcap_pcapng",
      [](const CaseFolder& f) {
        std::string s = ReadBytes(f.Pcap()).substr(0, 4096);
        SetU32(&s, 0, 0x0A0D0D0Au);
        return f.WithLidar("capture.pcapng", s);
      },
      {"capture.pcapng", "pcapng"});
  add("pcap_gzip",
      [](const CaseFolder& f) {
        std::string s = ReadBytes(f.Pcap()).substr(0, 4096);
        s[0] = '\x1f';
        s[1] = '\x8b';
        return f.WithLidar("lidar.pcap.gz", s);
      },
      {"lidar.pcap.gz"});
  add("pcap_wrong_link_type",
      [](const CaseFolder& f) {
        std::string s = ReadBytes(f.Pcap()).substr(0, 100000);
        SetU32(&s, 20, 105);  // IEEE 802.11
        return f.WithLidar("wifi.pcap", s);
      },
      {"wifi.pcap", "link"});
  add("pcap_huge_record_length",
      [](const CaseFolder& f) {
        std::string s = ReadBytes(f.Pcap()).substr(0, 100000);
        SetU32(&s, kPcapHeaderBytes + 8, 0xFFFFFFF0u);
        SetU32(&s, kPcapHeaderBytes + 12, 0xFFFFFFF0u);
        return f.WithLidar("huge.pcap", s);
      },
      {"huge.pcap"});
  add("pcap_foreign_traffic",
      [](const CaseFolder& f) {
        return f.WithLidar("dns.pcap", ForeignPcap(ReadBytes(f.Pcap()), 200, 53));
      },
      {"dns.pcap"});
  add("pcap_not_velodyne_payload",
      [](const CaseFolder& f) {
        return f.WithLidar("short_udp.pcap", ForeignPcap(ReadBytes(f.Pcap()), 200, 2368));
      },
      {"short_udp.pcap"});
  add("pcap_is_text",
      [](const CaseFolder& f) { return f.WithLidar("notes.pcap", "this is not a capture\n"); },
      {"notes.pcap"});
  add("pcap_other_model",
      [](const CaseFolder& f) {
        return f.Manifest(kReal + "/rust-lidar-utils/velodyne_vlp32.pcap", f.Sbet());
      },
      {"velodyne_vlp32.pcap"});
  add("pcap_disjoint_from_trajectory",
      [](const CaseFolder& f) {
        return f.Manifest(kReal + "/mrpt-velodyne/sample_velodyne_vlp16_gps.pcap", f.Sbet());
      },
      {"sample_velodyne_vlp16_gps.pcap"});
  add("velodyne_xml_broken",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "db.xml", "<boost_serialization><DB><points_><count>16");
        return f.WithManifestText("boresight_flight: 1\nlidar: {path: " + f.Pcap() +
                                  ", format: velodyne-pcap, calibration_xml: db.xml}\n"
                                  "trajectory: {path: " +
                                  f.Sbet() + ", format: sbet}\n");
      },
      {"db.xml"});
  // --- ASCII trajectories ---
  add("ascii_value_not_a_number",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "traj.txt",
                   "GPSTime Latitude Longitude H-Ell Roll Pitch Heading\n"
                   "1 41 -8 100 0 0 0\n2 41 -8 one 0 0 0\n");
        return f.Manifest(f.Pcap(), "traj.txt", "velodyne-pcap", "novatel-ascii");
      },
      {"traj.txt", "line 3", "'one'"});
  add("ascii_no_header",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "traj.txt", "1 41 -8 100 0 0 0\n");
        return f.Manifest(f.Pcap(), "traj.txt", "velodyne-pcap", "novatel-ascii");
      },
      {"traj.txt", "header"});
  add("ascii_columns_beyond_the_line",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "traj.csv", "1,41,-8,100,0,0,0\n");
        return f.Manifest(f.Pcap(), "traj.csv", "velodyne-pcap", "ascii",
                          "  columns: {time: 1, latitude: 2, longitude: 3, height: 4, roll: 5, "
                          "pitch: 6, heading: 9}\n");
      },
      {"traj.csv", "heading (column 9)"});
  add("ascii_radians_read_as_degrees_map",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "traj.csv", "1,41,-8,100,0,0,0\n");
        return f.Manifest(f.Pcap(), "traj.csv", "velodyne-pcap", "ascii",
                          "  columns: {time: 1, latitude: 2, longitude: 3, height: 4, roll: 5, "
                          "pitch: 6, heading: 7}\n  angle_units: rad\n");
      },
      {"traj.csv", "out of range"});
  add("ascii_pospac_columns_swapped",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "export.txt",
                   " TIME, DISTANCE, EASTING, NORTHING, ELLIPSOID HEIGHT, LONGITUDE, LATITUDE, "
                   "ELLIPSOID HEIGHT, ROLL, PITCH, HEADING, EAST VELOCITY, NORTH VELOCITY, UP "
                   "VELOCITY\n1 0 0 0 0 -8 41 100 0 0 0 0 0 0\n");
        return f.Manifest(f.Pcap(), "export.txt", "velodyne-pcap", "ascii",
                          "  preset: pospac-export\n");
      },
      {"export.txt", "LONGITUDE"});
  // --- LAS strips (the real leeward-aerial strip and its SBET) ---
  auto las = [](const CaseFolder& f, const std::string& name, const std::string& bytes,
                const std::string& more = "", const std::string& sbet = "") {
    WriteBytes(f.dir / name, bytes);
    return f.Manifest(name, sbet.empty() ? kReal + "/leeward-aerial/sbet.out" : sbet, "las", "sbet",
                      more + "production_body_from_lidar: {}\n");
  };
  add("las_point_count_wrong",
      [las](const CaseFolder& f) {
        std::string s = ReadBytes(kReal + "/leeward-aerial/points.las");
        SetU32(&s, 107, 999999);  // legacy point count
        return las(f, "count.las", s);
      },
      {"count.las", "point"});
  add("las_truncated",
      [las](const CaseFolder& f) {
        const std::string s = ReadBytes(kReal + "/leeward-aerial/points.las");
        return las(f, "cut.las", s.substr(0, s.size() - 1000));
      },
      {"cut.las"});
  add("las_laz",
      [las](const CaseFolder& f) {
        std::string s = ReadBytes(kReal + "/leeward-aerial/points.las");
        s[104] = static_cast<char>(s[104] | 0x80);  // the compression bit of the format byte
        return las(f, "strip.laz", s);
      },
      {"strip.laz", "LAZ"});
  add("las_not_las",
      [las](const CaseFolder& f) { return las(f, "strip.las", std::string(400, 'L')); },
      {"strip.las"});
  add("las_points_outside_the_trajectory",
      [las](const CaseFolder& f) {
        return las(f, "points.las", ReadBytes(kReal + "/leeward-aerial/points.las"), "",
                   f.Sbet());  // the simulated flight's trajectory: another day
      },
      {"points.las"});
  add("las_unknown_crs",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "points.las", ReadBytes(kReal + "/leeward-aerial/points.las"));
        return f.WithManifestText(
            "boresight_flight: 1\nlidar: {path: points.las, format: las, crs: EPSG:2154}\n"
            "trajectory: {path: " +
            kReal +
            "/leeward-aerial/sbet.out, format: sbet}\n"
            "production_body_from_lidar: {}\n");
      },
      {"EPSG:2154"});
  // --- PCD sweeps and bags ---
  add("pcd_sweeps_without_poses_origin",
      [](const CaseFolder& f) {
        return f.Manifest(kReal + "/pjlab-lidar2imu/top_center_lidar",
                          kReal + "/pjlab-lidar2imu/NovAtel-pose-lidar-time.txt", "pcd-sweeps",
                          "pose-3x4-text");
      },
      {"trajectory.origin"});
  add("pcd_truncated_sweep",
      [](const CaseFolder& f) {
        fs::create_directories(f.dir / "sweeps");
        const std::string s =
            ReadBytes(kReal + "/pjlab-lidar2imu/top_center_lidar/2021-10-26-16-21-29-468.pcd");
        WriteBytes(f.dir / "sweeps" / "2021-10-26-16-21-29-468.pcd", s.substr(0, s.size() / 2));
        return f.Manifest("sweeps", kReal + "/pjlab-lidar2imu/NovAtel-pose-lidar-time.txt",
                          "pcd-sweeps", "pose-3x4-text",
                          "  origin: {latitude_deg: 31, longitude_deg: 121, height_m: 10}\n");
      },
      {"2021-10-26-16-21-29-468.pcd"});
  add("bag_truncated",
      [](const CaseFolder& f) {
        const std::string s = ReadBytes(kReal + "/../ros/python_rosbag_ouster.bag");
        WriteBytes(f.dir / "cut.bag", s.substr(0, s.size() / 2));
        return f.Manifest("cut.bag", "cut.bag", "ros1-bag", "ros1-bag",
                          "  origin: {latitude_deg: 31, longitude_deg: 121, height_m: 10}\n");
      },
      {"cut.bag"});
  add("bag_is_a_pcap",
      [](const CaseFolder& f) {
        WriteBytes(f.dir / "lidar.bag", ReadBytes(f.Pcap()).substr(0, 5000));
        return f.Manifest("lidar.bag", f.Sbet(), "ros1-bag");
      },
      {"lidar.bag"});
  return c;
}

class CliBrokenInputsTest : public ::testing::TestWithParam<BrokenCase> {
 protected:
  static void SetUpTestSuite() {
    base_ = fs::absolute("broken_inputs_base");
    fs::remove_all(base_);
    const std::string command = std::string(BORESIGHT_CLI) +
                                " simulate --scenario demo --seed 1 --set max_duration_s=8"
                                " --out " +
                                base_.string() + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
  }
  static fs::path base_;
};

fs::path CliBrokenInputsTest::base_;

TEST_P(CliBrokenInputsTest, EndsWithAClearMessageAndWritesNothing) {
  const BrokenCase& c = GetParam();
  CaseFolder folder;
  folder.base = base_;
  folder.dir = fs::absolute("broken_inputs") / c.name;
  fs::remove_all(folder.dir);
  fs::create_directories(folder.dir);
  const fs::path out_dir = folder.dir / "out";
  fs::create_directories(out_dir);
  const fs::path out = out_dir / "calibration.yaml";
  WriteBytes(out, "previous calibration\n");
  const std::string base_sbet = ReadBytes(folder.Sbet());

  const std::string arguments = c.make(folder);
  const CliRun run = RunCli("calibrate " + arguments + " --out " + out.string() + " --report " +
                            (out_dir / "report.json").string());
  EXPECT_EQ(run.exit_code, 1) << run.output;
  for (const std::string& text : c.expected) EXPECT_THAT(run.output, HasSubstr(text));
  EXPECT_THAT(run.output, Not(HasSubstr("unexpected")));
  EXPECT_LT(run.seconds, 10.0);
  EXPECT_EQ(ReadBytes(out), "previous calibration\n");
  EXPECT_FALSE(fs::exists(out_dir / "report.json"));
  for (const auto& entry : fs::directory_iterator(out_dir)) {
    EXPECT_EQ(entry.path().filename(), "calibration.yaml") << "a file was written";
  }
  EXPECT_EQ(ReadBytes(folder.Sbet()), base_sbet) << "the unbroken input was changed";
  const std::size_t error = run.output.find("error:");
  std::printf("[%s] exit %d in %.2f s: %s", c.name.c_str(), run.exit_code, run.seconds,
              run.output.substr(error == std::string::npos ? 0 : error).c_str());
}

INSTANTIATE_TEST_SUITE_P(Corpus, CliBrokenInputsTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<BrokenCase>& info) {
                           return info.param.name;
                         });

// The corpus is as large as it says (distinct names, at least 50 inputs).
TEST(CliBrokenInputsCorpus, HoldsAtLeastFiftyDistinctInputs) {
  const std::vector<BrokenCase> cases = Cases();
  EXPECT_GE(cases.size(), 50u);
  std::vector<std::string> names;
  for (const BrokenCase& c : cases) names.push_back(c.name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());
}

}  // namespace

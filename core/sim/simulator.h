#pragma once
// Simulated calibration flights written as the files a real survey produces:
//   lidar.pcap       VLP-16 capture (classic libpcap; data packets on UDP 2368, position
//                    packets with $GPRMC and PPS locked on UDP 8308), at the sensor's rates
//   trajectory.out   Applanix SBET of the INS solution (noisy, default 200 Hz)
//   flight.yaml      the flight manifest (core/flight/flight_manifest.h), paths relative
//   truth.yaml       the true body_from_lidar and every knob needed to reproduce the run
//
// The models:
//  - scene (scene.h): "planes3" (thesis sec. 6.1) or "urban" (buildings, poles, trees);
//  - true trajectory (flight_path.h), evaluated analytically at the time of EVERY firing;
//  - VLP-16: 16 lasers -15..+15 deg, Velodyne's firing timing table
//    (core/lidar/velodyne_packet.h), rotation at spin_rate_hz, first hit along each ray within
//    max_range_m, Gaussian range noise; no return from the sky;
//  - INS: the true trajectory sampled at sbet_rate_hz, white noise on position and attitude
//    (or, optionally, time-correlated noise of the same sigma), optional per-line position
//    bias; velocities, accelerations and rates from the true motion;
//  - clocks: LiDAR timestamps are "us past the UTC hour" on the LiDAR clock, which runs
//    clock_offset_s ahead of GPS/INS time (so the correction a user would put into the
//    manifest's time.lidar_time_offset_s is -clock_offset_s; the manifest written says 0).
//
// Every knob has a name (the keys of `boresight simulate --set key=value` and of truth.yaml's
// `simulation:` map); see SimulationKnobs().

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/pose.h"
#include "core/sim/flight_path.h"
#include "core/sim/scene.h"
#include "core/util/progress.h"

namespace boresight {

struct SimulationOptions {
  std::string scenario = "demo";        // name of the scenario the options came from (free text)
  std::string pattern = "recommended";  // line pattern: thesis | recommended | demo
  std::string scene = "urban";          // planes3 | urban
  std::uint64_t seed = 1;               // noise (range, INS) random stream
  std::uint64_t scene_seed = 1;         // scene layout random stream (urban)
  double scale = 1.0;                   // multiplies line lengths (duration, points), (0, 20]
  double max_duration_s = 0.0;          // > 0: stop the flight after this long, s

  // Line pattern (BuildFlightLines): lines through (centre_east_m, centre_north_m).
  double centre_east_m = 0.0;      // local frame, m
  double centre_north_m = 0.0;     // local frame, m
  double line_heading_deg = 80.0;  // heading of the first line, deg from north, clockwise
  double line_length_m = 150.0;    // at scale 1, m
  double height_m = 40.0;          // first height above the ground, m
  double height_step_m = 30.0;     // the second height is height_m + height_step_m, m
  double lateral_offset_m = 60.0;  // offset of the same-heading line, m
  FlightPathOptions path;          // speed, turn radius, UAV roll and pitch
  // Per-line attitude (recommended, demo; the thesis pattern ignores them): lines at the
  // second height pitch by this much more (flown faster / into a headwind), deg; the lines
  // at the middle height get half of it.
  double upper_pitch_offset_deg = 0.0;
  // Roll of the perpendicular (C) lines in a crosswind, deg: + on C1, - on C2.
  double cross_roll_offset_deg = 0.0;
  // Body heading minus the direction of travel on the laterally offset line D1, deg; 180 flies
  // it tail first, leaning into the travel (pitch up by the lean). The only attitude change
  // that separates the lever arm's z from x: with the nose always ahead, z's along-track
  // effect sin(pitch) follows x's cos(pitch) on every line.
  double lateral_heading_offset_deg = 0.0;
  // The same on the return B2 at the second height (recommended only): 180 flies the faster
  // pair out and back without turning the nose, so that B1 and B2 share x's along-track
  // effect and differ in z's by 2 sin(pitch).
  double upper_return_heading_offset_deg = 0.0;

  // Sensor (VLP-16).
  double spin_rate_hz = 10.0;              // rotation rate, Hz (5..20)
  double start_azimuth_deg = 0.0;          // azimuth at the start of the flight, deg
  double min_range_m = 0.5;                // closer hits give no return, m
  double max_range_m = 100.0;              // farther hits give no return, m
  double range_noise_m = 0.015;            // range noise sigma, m
  double position_packet_rate_hz = 147.0;  // position packets per second (as real VLP-16s)

  // INS / SBET.
  double sbet_rate_hz = 200.0;              // SBET record rate, Hz
  double ins_sigma_horizontal_m = 0.02;     // white noise per horizontal axis, m
  double ins_sigma_vertical_m = 0.03;       // white noise on height, m
  double ins_sigma_roll_pitch_deg = 0.005;  // white noise on roll and pitch, deg
  double ins_sigma_heading_deg = 0.01;      // white noise on heading, deg
  double ins_correlation_time_s = 0.0;      // 0: white noise; > 0: Gauss-Markov time constant, s
  double line_bias_sigma_m = 0.0;           // per-line constant position bias sigma (each axis), m
  // Slowly wandering INS errors on top of the white noise (a post-processed GNSS/INS): a
  // first-order Gauss-Markov process per axis with these sigmas and correlation time.
  double ins_drift_sigma_horizontal_m = 0.0;    // per horizontal axis, m
  double ins_drift_sigma_vertical_m = 0.0;      // height, m
  double ins_drift_sigma_roll_pitch_deg = 0.0;  // roll and pitch, deg
  double ins_drift_sigma_heading_deg = 0.0;     // heading, deg
  double ins_drift_correlation_time_s = 60.0;   // s
  double clock_offset_s = 0.0;                  // LiDAR clock minus GPS time, s

  // Place and time.
  double latitude_deg = 41.1785;   // local origin (ground level), deg north
  double longitude_deg = -8.6068;  // deg east
  double ground_height_m = 150.0;  // ellipsoidal height of the ground (local z = 0), m
  std::string start_utc = "2026-06-15T10:20:00Z";  // UTC of flight time 0 (whole seconds)
  int leap_seconds = 18;                           // GPS - UTC, s

  // Scenes.
  Planes3SceneOptions planes3;
  UrbanSceneOptions urban;  // urban.seed is replaced by scene_seed

  Extrinsics truth_body_from_lidar;    // what the data were made with
  Extrinsics initial_body_from_lidar;  // the "tape-measure" guess written into flight.yaml

  void Check() const;  // throws Error explaining a bad option
};

// The built-in scenarios (body_from_lidar as roll, pitch, yaw deg / x, y, z m):
//   thesis              Ferreira 2018 sec. 6.1.1: planes3, one line flown both ways at 30 m,
//                       UAV roll 0, pitch 10, headings atan2(-5, 3) and atan2(5, -3), 5 m/s.
//                       truth 5, 77, 95 / 0.05, 0.10, 0.30; initial 0, 75, 90 / 0, 0, 0.36.
//   thesis-two-heights  the same with the return pass 10 m higher (sec. 6.1.3).
//   recommended         urban 200 m block; A1/A2 opposite pair at 40 m, C1/C2 perpendicular
//                       pair at 55 m, B1/B2 opposite pair at 70 m, D1 with A1's heading 60 m
//                       to the side (55 m); 150 m lines at 6 m/s, 12 m turns; UAV pitch -3 at
//                       40 m, -6 at 55 m, -9 at 70 m, roll +3 on C1 and -3 on C2 (crosswind),
//                       so that the lever arm's x and z separate; about 4.2 min. VLP-16 on its
//                       side, spin axis along the body's forward axis (nominal roll 90, pitch 0,
//                       yaw 90: the scan sweeps across the track): truth 91.3, -1.8, 88.6 / 0.12,
//                       -0.04, 0.21; initial 90, 0, 90 / 0.10, 0.00, 0.18.
//   realistic           recommended with a real flight's timing and INS errors: the LiDAR
//                       clock 5 ms behind GPS time (correct time.lidar_time_offset_s: +0.005,
//                       not known to the manifest) and INS errors wandering by 2.5 cm
//                       horizontally, 3 cm vertically, 0.004 deg roll/pitch and 0.008 deg
//                       heading with a 60 s correlation time, on top of the white noise.
//   survey-10min        realistic at scale 3 (about 11 min, 450 m lines) over a 600 m block
//                       with 108 buildings, 72 poles and 180 trees (recommended's density).
//   demo                urban 120 m block; A1/A2 opposite pair at 35 m, C1 perpendicular at
//                       47.5 m, D1 with A2's heading 50 m to the side at 60 m; 90 m lines at
//                       10 m/s, 10 m turns; UAV pitch -3 on A1/A2, -6 and roll +3 on C1, -9
//                       on D1; about 58 s. Same mount:
//                       truth 88.8, 1.4, 91.1 / 0.08, 0.05, 0.15;
//                       initial 90, 0, 90 / 0.05, 0.02, 0.12.
// Names of the built-in scenarios: thesis, thesis-two-heights, recommended, realistic,
// survey-10min, demo.
std::vector<std::string> ScenarioNames();
// The options of a scenario. Throws Error listing the known names for an unknown one.
SimulationOptions ScenarioOptions(const std::string& name);

// The knobs: name, current value as text, one-line help with unit.
struct SimulationKnob {
  std::string name;
  std::string value;
  std::string help;
};
std::vector<SimulationKnob> SimulationKnobs(const SimulationOptions& options);
// Sets one knob from text. Throws Error for an unknown key (listing the known ones) or a
// value that does not parse.
void SetSimulationKnob(const std::string& key, const std::string& value,
                       SimulationOptions* options);

// Shortest decimal text that reads back as the same double (knob values, truth.yaml).
std::string FormatDouble(double value);

// The pieces, for tests and tools that need the truth behind a simulated flight.
Scene BuildScene(const SimulationOptions& options);
std::vector<FlightLineSpec> BuildFlightLines(const SimulationOptions& options);
FlightPath BuildFlightPath(const SimulationOptions& options);
// Flight duration actually simulated (max_duration_s applied), s.
double SimulatedDuration(const SimulationOptions& options, const FlightPath& path);

// The time base: flight time 0 is start_utc.
struct SimulationTimeBase {
  std::int64_t start_unix_s = 0;  // UTC, s since 1970
  int gps_week = 0;
  double start_gps_sow = 0.0;  // GPS seconds of week at flight time 0
};
SimulationTimeBase TimeBase(const SimulationOptions& options);

struct SimulationSummary {
  std::string out_dir;
  std::string pcap_path, sbet_path, manifest_path, truth_path;
  std::uint64_t pcap_bytes = 0, sbet_bytes = 0;
  std::uint64_t firings = 0;  // laser firings simulated
  std::uint64_t points = 0;   // firings that returned
  std::uint64_t data_packets = 0;
  std::uint64_t position_packets = 0;
  std::uint64_t sbet_records = 0;
  int scene_triangles = 0;
  double flight_duration_s = 0.0;  // simulated flight time, s
  double wall_time_s = 0.0;        // time the simulation took, s
  // The INS attitude error (white noise and wander) averaged over the flight's records, deg:
  // the part of it that turns every line's LiDAR alike is a boresight error no processing
  // separates (truth.yaml: derived.mean_ins_attitude_error_deg).
  double mean_ins_roll_error_deg = 0.0;
  double mean_ins_pitch_error_deg = 0.0;
  double mean_ins_heading_error_deg = 0.0;
  std::string BriefReport() const;
};

// What truth.yaml holds, read back: the extrinsics and the options that reproduce the run.
struct SimulationTruth {
  Extrinsics body_from_lidar;          // the truth
  Extrinsics initial_body_from_lidar;  // the guess written into flight.yaml
  SimulationOptions options;           // every knob of the run
  int gps_week = 0;
  double start_gps_sow = 0.0;  // GPS seconds of week at flight time 0
};
// Reads truth.yaml. Throws Error naming the file and the key that is missing or wrong.
SimulationTruth ReadSimulationTruth(const std::string& truth_yaml_path);

// Simulates the flight and writes the four files into out_dir (created if missing). Same
// options -> byte-identical files. Throws Error for bad options or I/O failures and
// Cancelled when `progress` asks to stop (no partial files are left under the final names).
SimulationSummary SimulateFlight(const SimulationOptions& options, const std::string& out_dir,
                                 ProgressSink* progress = nullptr);

}  // namespace boresight

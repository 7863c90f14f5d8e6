// Scenario definitions, the knob table and the line patterns.
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <type_traits>

#include "core/lidar/nmea.h"
#include "core/sim/simulator.h"
#include "core/util/error.h"

namespace boresight {
namespace {

using Eigen::Vector2d;

}  // namespace

std::string FormatDouble(double v) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, result.ptr);
}

namespace {

double ParseDouble(const std::string& key, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    throw Error("simulation knob " + key + ": '" + text + "' is not a number");
  }
  return v;
}

std::int64_t ParseInteger(const std::string& key, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    throw Error("simulation knob " + key + ": '" + text + "' is not an integer");
  }
  return v;
}

struct KnobDef {
  const char* name;
  const char* help;
  std::function<std::string(const SimulationOptions&)> get;
  std::function<void(SimulationOptions*, const std::string&, const std::string&)> set;
};

template <typename Access>
KnobDef Real(const char* name, const char* help, Access access) {
  return KnobDef{name, help,
                 [access](const SimulationOptions& o) {
                   return FormatDouble(access(const_cast<SimulationOptions&>(o)));
                 },
                 [access](SimulationOptions* o, const std::string& key, const std::string& text) {
                   access(*o) = ParseDouble(key, text);
                 }};
}

template <typename Access>
KnobDef Integer(const char* name, const char* help, Access access) {
  return KnobDef{
      name, help,
      [access](const SimulationOptions& o) {
        return std::to_string(access(const_cast<SimulationOptions&>(o)));
      },
      [access](SimulationOptions* o, const std::string& key, const std::string& text) {
        const std::int64_t v = ParseInteger(key, text);
        using T = std::decay_t<decltype(access(*o))>;
        if (std::is_unsigned<T>::value && v < 0) {
          throw Error("simulation knob " + key + ": must not be negative");
        }
        if (!std::is_same<T, std::uint64_t>::value && (v < -2147483647ll || v > 2147483647ll)) {
          throw Error("simulation knob " + key + ": out of range");
        }
        access(*o) = static_cast<T>(v);
      }};
}

template <typename Access>
KnobDef Text(const char* name, const char* help, Access access) {
  return KnobDef{
      name, help,
      [access](const SimulationOptions& o) { return access(const_cast<SimulationOptions&>(o)); },
      [access](SimulationOptions* o, const std::string&, const std::string& text) {
        access(*o) = text;
      }};
}

#define BORESIGHT_FIELD(expr) \
  [](SimulationOptions & o) -> auto& { return o.expr; }

const std::vector<KnobDef>& KnobTable() {
  static const std::vector<KnobDef> table = {
      Text("scenario", "scenario name (free text, recorded)", BORESIGHT_FIELD(scenario)),
      Text("pattern", "line pattern: thesis | recommended | demo", BORESIGHT_FIELD(pattern)),
      Text("scene", "scene: planes3 | urban", BORESIGHT_FIELD(scene)),
      Integer("seed", "noise random seed", BORESIGHT_FIELD(seed)),
      Integer("scene_seed", "scene layout random seed (urban)", BORESIGHT_FIELD(scene_seed)),
      Real("scale", "multiplies the line lengths (point count, duration)", BORESIGHT_FIELD(scale)),
      Real("max_duration_s", "stop the flight after this many seconds (0 = whole pattern), s",
           BORESIGHT_FIELD(max_duration_s)),
      Real("centre_east_m", "pattern centre, local east, m", BORESIGHT_FIELD(centre_east_m)),
      Real("centre_north_m", "pattern centre, local north, m", BORESIGHT_FIELD(centre_north_m)),
      Real("line_heading_deg", "heading of the first line, deg clockwise from north",
           BORESIGHT_FIELD(line_heading_deg)),
      Real("line_length_m", "line length at scale 1, m", BORESIGHT_FIELD(line_length_m)),
      Real("height_m", "first flying height above the ground, m", BORESIGHT_FIELD(height_m)),
      Real("height_step_m", "second height minus the first, m", BORESIGHT_FIELD(height_step_m)),
      Real("lateral_offset_m", "lateral offset of the same-heading line, m",
           BORESIGHT_FIELD(lateral_offset_m)),
      Real("speed_mps", "ground speed, m/s", BORESIGHT_FIELD(path.speed_mps)),
      Real("turn_radius_m", "radius of the turns between lines, m",
           BORESIGHT_FIELD(path.turn_radius_m)),
      Real("upper_pitch_offset_deg",
           "extra UAV pitch on the lines at the second height (half at the middle one), deg",
           BORESIGHT_FIELD(upper_pitch_offset_deg)),
      Real("cross_roll_offset_deg", "extra UAV roll on C1 (+) and C2 (-) in a crosswind, deg",
           BORESIGHT_FIELD(cross_roll_offset_deg)),
      Real("lateral_heading_offset_deg",
           "body heading minus travel on the offset line D1 (180 = tail first), deg",
           BORESIGHT_FIELD(lateral_heading_offset_deg)),
      Real("upper_return_heading_offset_deg",
           "body heading minus travel on the return B2 at the second height (180 = tail first, "
           "recommended only), deg",
           BORESIGHT_FIELD(upper_return_heading_offset_deg)),
      Real("uav_roll_deg", "UAV roll held during the flight, deg", BORESIGHT_FIELD(path.roll_deg)),
      Real("uav_pitch_deg", "UAV pitch held during the flight (+ nose up), deg",
           BORESIGHT_FIELD(path.pitch_deg)),
      Real("spin_rate_hz", "VLP-16 rotation rate, Hz (5..20)", BORESIGHT_FIELD(spin_rate_hz)),
      Real("start_azimuth_deg", "VLP-16 azimuth at flight time 0, deg",
           BORESIGHT_FIELD(start_azimuth_deg)),
      Real("min_range_m", "closer hits give no return, m", BORESIGHT_FIELD(min_range_m)),
      Real("max_range_m", "farther hits give no return, m", BORESIGHT_FIELD(max_range_m)),
      Real("range_noise_m", "range noise sigma, m", BORESIGHT_FIELD(range_noise_m)),
      Real("position_packet_rate_hz", "VLP-16 position packets per second, Hz",
           BORESIGHT_FIELD(position_packet_rate_hz)),
      Real("sbet_rate_hz", "SBET record rate, Hz", BORESIGHT_FIELD(sbet_rate_hz)),
      Real("ins_sigma_horizontal_m", "INS position noise per horizontal axis, m",
           BORESIGHT_FIELD(ins_sigma_horizontal_m)),
      Real("ins_sigma_vertical_m", "INS height noise, m", BORESIGHT_FIELD(ins_sigma_vertical_m)),
      Real("ins_sigma_roll_pitch_deg", "INS roll and pitch noise, deg",
           BORESIGHT_FIELD(ins_sigma_roll_pitch_deg)),
      Real("ins_sigma_heading_deg", "INS heading noise, deg",
           BORESIGHT_FIELD(ins_sigma_heading_deg)),
      Real("ins_correlation_time_s",
           "INS noise correlation time (0 = white noise; > 0 = Gauss-Markov), s",
           BORESIGHT_FIELD(ins_correlation_time_s)),
      Real("line_bias_sigma_m", "per-line constant INS position bias sigma per axis (0 = off), m",
           BORESIGHT_FIELD(line_bias_sigma_m)),
      Real("ins_drift_sigma_horizontal_m",
           "wandering INS position error per horizontal axis (Gauss-Markov; 0 = off), m",
           BORESIGHT_FIELD(ins_drift_sigma_horizontal_m)),
      Real("ins_drift_sigma_vertical_m", "wandering INS height error (0 = off), m",
           BORESIGHT_FIELD(ins_drift_sigma_vertical_m)),
      Real("ins_drift_sigma_roll_pitch_deg", "wandering INS roll and pitch error (0 = off), deg",
           BORESIGHT_FIELD(ins_drift_sigma_roll_pitch_deg)),
      Real("ins_drift_sigma_heading_deg", "wandering INS heading error (0 = off), deg",
           BORESIGHT_FIELD(ins_drift_sigma_heading_deg)),
      Real("ins_drift_correlation_time_s", "correlation time of the wandering INS errors, s",
           BORESIGHT_FIELD(ins_drift_correlation_time_s)),
      Real("clock_offset_s", "LiDAR clock minus GPS time (0 = off), s",
           BORESIGHT_FIELD(clock_offset_s)),
      Real("latitude_deg", "local origin latitude, deg", BORESIGHT_FIELD(latitude_deg)),
      Real("longitude_deg", "local origin longitude, deg", BORESIGHT_FIELD(longitude_deg)),
      Real("ground_height_m", "ellipsoidal height of the ground, m",
           BORESIGHT_FIELD(ground_height_m)),
      Text("start_utc", "UTC of flight time 0, YYYY-MM-DDThh:mm:ssZ", BORESIGHT_FIELD(start_utc)),
      Integer("leap_seconds", "GPS - UTC, s", BORESIGHT_FIELD(leap_seconds)),
      Real("planes3_size_m", "planes3: side of the ground and wall length, m",
           BORESIGHT_FIELD(planes3.size_m)),
      Real("planes3_wall_height_m", "planes3: wall height, m",
           BORESIGHT_FIELD(planes3.wall_height_m)),
      Real("urban_size_m", "urban: side of the block, m", BORESIGHT_FIELD(urban.size_m)),
      Integer("urban_buildings", "urban: number of buildings",
              BORESIGHT_FIELD(urban.building_count)),
      Integer("urban_poles", "urban: number of poles", BORESIGHT_FIELD(urban.pole_count)),
      Integer("urban_trees", "urban: number of trees", BORESIGHT_FIELD(urban.tree_count)),
      Integer("urban_facets_per_tree", "urban: facets per tree crown",
              BORESIGHT_FIELD(urban.facets_per_tree)),
      Real("truth_roll_deg", "true body_from_lidar roll, deg",
           BORESIGHT_FIELD(truth_body_from_lidar.roll_deg)),
      Real("truth_pitch_deg", "true body_from_lidar pitch, deg",
           BORESIGHT_FIELD(truth_body_from_lidar.pitch_deg)),
      Real("truth_yaw_deg", "true body_from_lidar yaw, deg",
           BORESIGHT_FIELD(truth_body_from_lidar.yaw_deg)),
      Real("truth_x_m", "true lever arm x (body), m", BORESIGHT_FIELD(truth_body_from_lidar.x_m)),
      Real("truth_y_m", "true lever arm y (body), m", BORESIGHT_FIELD(truth_body_from_lidar.y_m)),
      Real("truth_z_m", "true lever arm z (body), m", BORESIGHT_FIELD(truth_body_from_lidar.z_m)),
      Real("initial_roll_deg", "initial guess roll (manifest), deg",
           BORESIGHT_FIELD(initial_body_from_lidar.roll_deg)),
      Real("initial_pitch_deg", "initial guess pitch, deg",
           BORESIGHT_FIELD(initial_body_from_lidar.pitch_deg)),
      Real("initial_yaw_deg", "initial guess yaw, deg",
           BORESIGHT_FIELD(initial_body_from_lidar.yaw_deg)),
      Real("initial_x_m", "initial guess lever arm x, m",
           BORESIGHT_FIELD(initial_body_from_lidar.x_m)),
      Real("initial_y_m", "initial guess lever arm y, m",
           BORESIGHT_FIELD(initial_body_from_lidar.y_m)),
      Real("initial_z_m", "initial guess lever arm z, m",
           BORESIGHT_FIELD(initial_body_from_lidar.z_m)),
  };
  return table;
}

#undef BORESIGHT_FIELD

Extrinsics MakeExtrinsics(double roll, double pitch, double yaw, double x, double y, double z) {
  Extrinsics e;
  e.roll_deg = roll;
  e.pitch_deg = pitch;
  e.yaw_deg = yaw;
  e.x_m = x;
  e.y_m = y;
  e.z_m = z;
  return e;
}

// East/north unit vector of a heading (clockwise from north).
Vector2d HeadingDir(double heading_deg) {
  const double h = DegToRad(heading_deg);
  return Vector2d(std::sin(h), std::cos(h));
}

FlightLineSpec Line(const Vector2d& from, const Vector2d& to, double height_m,
                    double pitch_offset_deg = 0.0, double roll_offset_deg = 0.0) {
  FlightLineSpec line;
  line.start_en_m = from;
  line.end_en_m = to;
  line.height_m = height_m;
  line.pitch_offset_deg = pitch_offset_deg;
  line.roll_offset_deg = roll_offset_deg;
  return line;
}

// The same lean into the travel (path pitch plus `pitch_offset_deg`, nose down when < 0) with
// the nose turned `heading_offset_deg` clockwise from the travel: lean forward by L is pitch
// -L, lean right is roll +L, and the travel lies at -heading_offset from the nose.
FlightLineSpec TurnedLine(const Vector2d& from, const Vector2d& to, double height_m,
                          double path_pitch_deg, double pitch_offset_deg,
                          double heading_offset_deg) {
  const double lean = -(path_pitch_deg + pitch_offset_deg);
  const double h = DegToRad(heading_offset_deg);
  FlightLineSpec line = Line(from, to, height_m);
  line.heading_offset_deg = heading_offset_deg;
  line.pitch_offset_deg = -lean * std::cos(h) - path_pitch_deg;
  line.roll_offset_deg = -lean * std::sin(h);
  return line;
}

}  // namespace

void SimulationOptions::Check() const {
  Require(pattern == "thesis" || pattern == "recommended" || pattern == "demo",
          "simulation: pattern must be thesis, recommended or demo (is '" + pattern + "')");
  Require(scene == "planes3" || scene == "urban",
          "simulation: scene must be planes3 or urban (is '" + scene + "')");
  Require(scale > 0.0 && scale <= 20.0, "simulation: scale must be in (0, 20]");
  Require(line_length_m * scale >= 2.0, "simulation: line_length_m * scale must be >= 2 m");
  Require(max_duration_s >= 0.0, "simulation: max_duration_s must be >= 0");
  Require(height_m > 2.0 && height_m < 1000.0, "simulation: height_m must be in (2, 1000) m");
  Require(height_m + height_step_m > 2.0, "simulation: height_m + height_step_m must be > 2 m");
  path.Check();
  Require(std::abs(lateral_heading_offset_deg) <= 180.0,
          "simulation: lateral_heading_offset_deg must be within 180 deg");
  Require(std::abs(upper_return_heading_offset_deg) <= 180.0,
          "simulation: upper_return_heading_offset_deg must be within 180 deg");
  Require(std::abs(path.pitch_deg + upper_pitch_offset_deg) < 45.0 &&
              std::abs(path.roll_deg) + std::abs(cross_roll_offset_deg) < 45.0,
          "simulation: UAV pitch and roll with the per-line offsets must be within 45 deg");
  Require(spin_rate_hz >= 5.0 && spin_rate_hz <= 20.0, "simulation: spin_rate_hz in [5, 20]");
  Require(min_range_m >= 0.0 && min_range_m < max_range_m,
          "simulation: need 0 <= min_range_m < max_range_m");
  Require(max_range_m <= 130.0, "simulation: max_range_m must be <= 130 (VLP-16 packet limit)");
  Require(range_noise_m >= 0.0 && range_noise_m < 1.0, "simulation: range_noise_m in [0, 1) m");
  Require(position_packet_rate_hz >= 1.0 && position_packet_rate_hz <= 1000.0,
          "simulation: position_packet_rate_hz in [1, 1000]");
  Require(sbet_rate_hz >= 1.0 && sbet_rate_hz <= 2000.0, "simulation: sbet_rate_hz in [1, 2000]");
  Require(ins_sigma_horizontal_m >= 0 && ins_sigma_vertical_m >= 0 &&
              ins_sigma_roll_pitch_deg >= 0 && ins_sigma_heading_deg >= 0 && line_bias_sigma_m >= 0,
          "simulation: INS noise sigmas must be >= 0");
  Require(std::abs(clock_offset_s) <= 10.0, "simulation: |clock_offset_s| must be <= 10 s");
  Require(ins_drift_sigma_horizontal_m >= 0 && ins_drift_sigma_vertical_m >= 0 &&
              ins_drift_sigma_roll_pitch_deg >= 0 && ins_drift_sigma_heading_deg >= 0,
          "simulation: INS drift sigmas must be >= 0");
  Require(ins_drift_correlation_time_s > 0 && std::isfinite(ins_drift_correlation_time_s),
          "simulation: ins_drift_correlation_time_s must be > 0");
  Require(std::abs(latitude_deg) <= 85.0, "simulation: |latitude_deg| must be <= 85");
  Require(std::abs(longitude_deg) <= 180.0, "simulation: |longitude_deg| must be <= 180");
  Require(leap_seconds >= 0 && leap_seconds <= 100, "simulation: leap_seconds in [0, 100]");
  TimeBase(*this);  // validates start_utc
  if (scene == "planes3") planes3.Check();
  if (scene == "urban") urban.Check();
}

std::vector<std::string> ScenarioNames() {
  return {"thesis", "thesis-two-heights", "recommended", "realistic", "survey-10min", "demo"};
}

SimulationOptions ScenarioOptions(const std::string& name) {
  SimulationOptions o;
  o.scenario = name;
  if (name == "thesis" || name == "thesis-two-heights") {
    // Ferreira 2018, sec. 6.1.1 / 6.1.3.
    o.pattern = "thesis";
    o.scene = "planes3";
    o.planes3.size_m = 60.0;
    o.planes3.wall_height_m = 20.0;
    o.centre_east_m = 15.0;
    o.centre_north_m = 15.0;
    o.line_heading_deg = RadToDeg(std::atan2(-5.0, 3.0));  // about -59.04 deg
    o.line_length_m = 120.0;
    o.height_m = 30.0;
    o.height_step_m = name == "thesis" ? 0.0 : 10.0;
    o.path.speed_mps = 5.0;
    o.path.turn_radius_m = 10.0;
    o.path.roll_deg = 0.0;
    o.path.pitch_deg = 10.0;
    o.truth_body_from_lidar = MakeExtrinsics(5.0, 77.0, 95.0, 0.05, 0.10, 0.30);
    o.initial_body_from_lidar = MakeExtrinsics(0.0, 75.0, 90.0, 0.0, 0.0, 0.36);
    return o;
  }
  if (name == "realistic") {
    SimulationOptions r = ScenarioOptions("recommended");
    r.scenario = name;
    r.clock_offset_s = -0.005;
    r.ins_drift_sigma_horizontal_m = 0.025;
    r.ins_drift_sigma_vertical_m = 0.03;
    r.ins_drift_sigma_roll_pitch_deg = 0.004;
    r.ins_drift_sigma_heading_deg = 0.008;
    r.ins_drift_correlation_time_s = 60.0;
    return r;
  }
  if (name == "survey-10min") {
    // `realistic` three times as long over a block three times as wide, its buildings, poles
    // and trees as dense: every line and turn sees the town, as on a real survey (a larger
    // `scale` alone runs the lines and the turns past the 200 m block).
    SimulationOptions s = ScenarioOptions("realistic");
    s.scenario = name;
    s.scale = 3.0;
    s.urban.size_m = 600.0;
    s.urban.building_count = 108;
    s.urban.pole_count = 72;
    s.urban.tree_count = 180;
    return s;
  }
  if (name == "recommended" || name == "demo") {
    // The VLP-16 lies on its side with its spin axis along the body's forward axis
    // (roll 90, yaw 90: lidar z -> body x, azimuth 0 -> body down, lidar x -> body right), so
    // each rotation sweeps a plane across the track below the UAV; the truth adds a mounting
    // misalignment of 1-2 deg per axis and a lever arm of a few centimetres to decimetres,
    // the initial guess is the nominal drawing value with a tape-measured lever arm.
    // A single body pitch on every line leaves the lever arm's x and z inseparable (their
    // vertical effect x sin(pitch) + z cos(pitch) is the same on every line and is absorbed by
    // the plane offsets), so the lines differ in attitude as a real multirotor's do: -3 deg
    // (cruise) at the first height, -9 deg at the second (flown faster, as at about 10 m/s
    // against 5 m/s; the simulated ground speed stays one value), -6 deg at the middle one, and
    // +/-3 deg of crosswind roll on the perpendicular lines. With the nose always ahead, z's
    // along-track effect (sin pitch) still follows x's (cos pitch) on every line, so
    // both fly their offset line D1 tail first (leaning into the travel: pitch up), which a
    // multirotor does as easily; measured, seed 1: z's 1 sigma 19.7 -> 8.0 mm on recommended
    // (scale 1), 28.9 -> 16.8 mm on demo.
    o.scene = "urban";
    o.path.roll_deg = 0.0;
    o.path.pitch_deg = -3.0;
    o.upper_pitch_offset_deg = -6.0;
    o.cross_roll_offset_deg = 3.0;
    o.line_heading_deg = 80.0;
    if (name == "recommended") {
      o.pattern = "recommended";
      o.urban.size_m = 200.0;
      o.urban.building_count = 12;
      o.urban.pole_count = 8;
      o.urban.tree_count = 20;
      o.line_length_m = 150.0;
      o.height_m = 40.0;
      o.height_step_m = 30.0;
      o.lateral_offset_m = 60.0;
      o.lateral_heading_offset_deg = 180.0;
      o.path.speed_mps = 6.0;
      o.path.turn_radius_m = 12.0;
      o.truth_body_from_lidar = MakeExtrinsics(91.3, -1.8, 88.6, 0.12, -0.04, 0.21);
      o.initial_body_from_lidar = MakeExtrinsics(90.0, 0.0, 90.0, 0.10, 0.0, 0.18);
    } else {
      o.pattern = "demo";
      o.urban.size_m = 120.0;
      o.urban.building_count = 7;
      o.urban.pole_count = 4;
      o.urban.tree_count = 8;
      o.line_length_m = 90.0;
      o.height_m = 35.0;
      o.height_step_m = 25.0;
      o.lateral_offset_m = 50.0;
      o.lateral_heading_offset_deg = 180.0;
      o.path.speed_mps = 10.0;
      o.path.turn_radius_m = 10.0;
      o.truth_body_from_lidar = MakeExtrinsics(88.8, 1.4, 91.1, 0.08, 0.05, 0.15);
      o.initial_body_from_lidar = MakeExtrinsics(90.0, 0.0, 90.0, 0.05, 0.02, 0.12);
    }
    return o;
  }
  std::string known;
  for (const auto& n : ScenarioNames()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown scenario '" + name + "' (known: " + known + ")");
}

std::vector<SimulationKnob> SimulationKnobs(const SimulationOptions& options) {
  std::vector<SimulationKnob> knobs;
  for (const KnobDef& def : KnobTable()) knobs.push_back({def.name, def.get(options), def.help});
  return knobs;
}

void SetSimulationKnob(const std::string& key, const std::string& value,
                       SimulationOptions* options) {
  for (const KnobDef& def : KnobTable()) {
    if (key == def.name) {
      def.set(options, key, value);
      return;
    }
  }
  std::string known;
  for (const KnobDef& def : KnobTable())
    known += (known.empty() ? "" : ", ") + std::string(def.name);
  throw Error("unknown simulation knob '" + key + "'; known knobs: " + known);
}

Scene BuildScene(const SimulationOptions& options) {
  if (options.scene == "planes3") return MakePlanes3Scene(options.planes3);
  if (options.scene == "urban") {
    UrbanSceneOptions urban = options.urban;
    urban.seed = options.scene_seed;
    return MakeUrbanScene(urban);
  }
  throw Error("simulation: unknown scene '" + options.scene + "'");
}

std::vector<FlightLineSpec> BuildFlightLines(const SimulationOptions& o) {
  const Vector2d c(o.centre_east_m, o.centre_north_m);
  const double half = 0.5 * o.line_length_m * o.scale;
  const Vector2d u = HeadingDir(o.line_heading_deg);
  const Vector2d n = HeadingDir(o.line_heading_deg + 90.0);  // right of u
  const double r = o.path.turn_radius_m;
  const double h1 = o.height_m, h2 = o.height_m + o.height_step_m;
  const double h3 = o.height_m + 0.5 * o.height_step_m;
  std::vector<FlightLineSpec> lines;
  if (o.pattern == "thesis") {
    // One line flown both ways (the return at h2).
    lines.push_back(Line(c - half * u, c + half * u, h1));
    lines.push_back(Line(c + half * u, c - half * u, h2));
    return lines;
  }
  // Opposite pairs are flown 2 r apart so that each reversal is a plain half circle; the
  // changes of height happen on the longer transits (climbs stay gentle).
  //   recommended: A1/A2 opposite pair at h1, C1/C2 perpendicular pair at h3, B1/B2 opposite
  //                pair at h2, D1 travelling as A1 and B1 with a large lateral offset (h3),
  //                flown with the nose turned by lateral_heading_offset_deg (tail first);
  //   demo:        A1/A2 opposite pair at h1, C1 perpendicular at h3, D1 at h2 travelling as
  //                A2, laterally offset, its nose turned by lateral_heading_offset_deg.
  // Attitude: lines at h2 add upper_pitch_offset_deg to the UAV pitch, lines at h3 half of it;
  // C1/C2 add +/- cross_roll_offset_deg of roll.
  const bool full = o.pattern == "recommended";
  const double dp2 = o.upper_pitch_offset_deg, dp3 = 0.5 * o.upper_pitch_offset_deg;
  const double dr = o.cross_roll_offset_deg;
  lines.push_back(Line(c - half * u - r * n, c + half * u - r * n, h1));           // A1
  lines.push_back(Line(c + half * u + r * n, c - half * u + r * n, h1));           // A2
  lines.push_back(Line(c - half * n + r * u, c + half * n + r * u, h3, dp3, dr));  // C1
  const Vector2d d = c + o.lateral_offset_m * n;
  if (full) {
    lines.push_back(Line(c + half * n - r * u, c - half * n - r * u, h3, dp3, -dr));  // C2
    lines.push_back(Line(c - half * u - r * n, c + half * u - r * n, h2, dp2));       // B1
    lines.push_back(TurnedLine(c + half * u + r * n, c - half * u + r * n, h2, o.path.pitch_deg,
                               dp2, o.upper_return_heading_offset_deg));  // B2
    lines.push_back(TurnedLine(d - half * u, d + half * u, h3, o.path.pitch_deg, dp3,
                               o.lateral_heading_offset_deg));  // D1, travel u
  } else {
    lines.push_back(TurnedLine(d + half * u, d - half * u, h2, o.path.pitch_deg, dp2,
                               o.lateral_heading_offset_deg));  // D1, travel -u
  }
  return lines;
}

FlightPath BuildFlightPath(const SimulationOptions& options) {
  return FlightPath(BuildFlightLines(options), options.path);
}

double SimulatedDuration(const SimulationOptions& options, const FlightPath& path) {
  if (options.max_duration_s > 0.0) return std::min(options.max_duration_s, path.duration_s());
  return path.duration_s();
}

SimulationTimeBase TimeBase(const SimulationOptions& options) {
  int year, month, day, hour, minute, second;
  char tail = 0;
  const int n = std::sscanf(options.start_utc.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%c", &year, &month,
                            &day, &hour, &minute, &second, &tail);
  if (n != 7 || tail != 'Z' || month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 ||
      minute > 59 || second > 59 || year < 1981 || year > 2099 || hour < 0 || minute < 0 ||
      second < 0) {
    throw Error("simulation knob start_utc: '" + options.start_utc +
                "' is not a UTC time like 2026-06-15T10:20:00Z");
  }
  SimulationTimeBase base;
  base.start_unix_s = DaysFromCivil(year, month, day) * 86400 + hour * 3600 + minute * 60 + second;
  const double gps_s =
      static_cast<double>(base.start_unix_s) - kUnixToGpsEpochS + options.leap_seconds;
  base.gps_week = static_cast<int>(std::floor(gps_s / kSecondsPerWeek));
  base.start_gps_sow = gps_s - base.gps_week * kSecondsPerWeek;
  return base;
}

}  // namespace boresight

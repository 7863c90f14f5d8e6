#include "core/flight/flight_manifest.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <utility>

#include "core/flight/flight_manifest_paths.h"
#include "core/geometry/crs.h"
#include "core/lidar/lidar_reader.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace fs = std::filesystem;
namespace {

// Reads typed values from one manifest, with messages naming the file, line and key.
class ManifestParser {
 public:
  ManifestParser(std::string path, fs::path folder)
      : path_(std::move(path)), folder_(std::move(folder)) {}

  static int Line(const YAML::Node& node) { return node.IsDefined() ? node.Mark().line : -1; }

  // line: 0-based, or -1 when unknown.
  [[noreturn]] void Fail(int line, const std::string& key, const std::string& problem) const {
    std::ostringstream message;
    if (line >= 0) message << "line " << line + 1 << ": ";
    message << "key '" << key << "': " << problem;
    throw Error(FileErrorMessage(path_, message.str()));
  }

  // The map at `key` (or the root for an empty key). Optional maps may be absent.
  YAML::Node Map(const YAML::Node& parent, const std::string& name, const std::string& key,
                 bool required, const std::set<std::string>& allowed) const {
    const YAML::Node node = parent[name];
    if (!node.IsDefined() || node.IsNull()) {
      if (required) Fail(-1, key, "is missing");
      return YAML::Node();
    }
    if (!node.IsMap()) Fail(Line(node), key, "must be a map of keys");
    CheckKeys(node, key, allowed);
    return node;
  }

  void CheckKeys(const YAML::Node& map, const std::string& prefix,
                 const std::set<std::string>& allowed) const {
    for (const auto& entry : map) {
      const std::string name = entry.first.as<std::string>();
      if (allowed.count(name) == 0) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(Line(entry.first), prefix.empty() ? name : prefix + "." + name,
             "unknown key (expected one of: " + list + ")");
      }
    }
  }

  template <typename T>
  bool Read(const YAML::Node& parent, const std::string& name, const std::string& key,
            const char* type_name, bool required, T* value) const {
    if (!parent.IsDefined() || !parent.IsMap()) {
      if (required) Fail(-1, key, "is missing");
      return false;
    }
    const YAML::Node node = parent[name];
    if (!node.IsDefined()) {
      if (required) Fail(-1, key, "is missing");
      return false;
    }
    if (!node.IsScalar() || !YAML::convert<T>::decode(node, *value)) {
      const std::string got = node.IsScalar() ? "'" + node.Scalar() + "'"
                              : node.IsNull() ? "nothing"
                                              : "a map or list";
      Fail(Line(node), key, std::string("must be ") + type_name + ", got " + got);
    }
    return true;
  }

  std::string ReadString(const YAML::Node& parent, const std::string& name, const std::string& key,
                         bool required, const std::string& fallback = "") const {
    std::string value = fallback;
    if (parent.IsDefined() && parent.IsMap() && parent[name].IsDefined() && parent[name].IsNull() &&
        !required) {
      return fallback;
    }
    Read(parent, name, key, "text", required, &value);
    return value;
  }

  // A path relative to the manifest's folder (or absolute) that must exist (a file, or also a
  // folder when allow_folder).
  std::string ReadExistingPath(const YAML::Node& parent, const std::string& name,
                               const std::string& key, bool required,
                               bool allow_folder = false) const {
    const std::string text = ReadString(parent, name, key, required);
    if (text.empty()) {
      if (required) Fail(Line(parent[name]), key, "is empty (a file name is required)");
      return "";
    }
    const fs::path resolved = fs::path(text).is_absolute() ? fs::path(text).lexically_normal()
                                                           : (folder_ / text).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(resolved, ec) && !(allow_folder && fs::is_directory(resolved, ec))) {
      // Say what is there instead, when something is.
      const fs::file_status link = fs::symlink_status(resolved, ec);
      std::string problem = "does not exist";
      if (fs::is_directory(resolved, ec)) {
        problem = "is a folder, not a file";
      } else if (fs::is_symlink(link)) {
        (void)fs::status(resolved, ec);
        problem = ec == std::errc::too_many_symbolic_link_levels ? "is a loop of symbolic links"
                                                                 : "is a symbolic link to nothing";
      } else if (fs::exists(link)) {
        problem = "is not a regular file";
      }
      Fail(Line(parent[name]), key,
           std::string(allow_folder ? "file or folder '" : "file '") + text + "' " + problem +
               " (looked for " + resolved.string() + ")");
    }
    return resolved.string();
  }

  void CheckOneOf(const YAML::Node& parent, const std::string& name, const std::string& key,
                  const std::string& value, const std::vector<std::string>& allowed) const {
    if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return;
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
    Fail(Line(parent[name]), key, "'" + value + "' is not one of: " + list);
  }

 private:
  std::string path_;
  fs::path folder_;
};

}  // namespace

namespace detail {
fs::path AbsoluteFolderOf(const std::string& path) {
  std::error_code ec;
  fs::path absolute = fs::absolute(fs::path(path), ec);
  if (ec) absolute = fs::path(path);
  return absolute.lexically_normal().parent_path();
}
}  // namespace detail

const std::vector<std::string>& TrajectoryFormats() {
  static const std::vector<std::string> formats = {
      "sbet", "novatel-ascii", "ascii", "pose-text", "pose-3x4-text", "ros1-bag", "ros2-bag"};
  return formats;
}

const std::vector<std::string>& ManifestLidarFormats() {
  static const std::vector<std::string> formats = [] {
    std::vector<std::string> f = LidarFormats();
    f.push_back("las");
    return f;
  }();
  return formats;
}

const std::vector<std::string>& LidarModels() {
  static const std::vector<std::string> models = {"VLP-16", "VLP-32C", "HDL-32E"};
  return models;
}

FlightManifest LoadFlightManifest(const std::string& given_path) {
  std::error_code ec;
  std::string path = given_path;
  if (fs::is_directory(given_path, ec)) {
    // A flight's folder stands for its flight.yaml.
    const fs::path inside = fs::path(given_path) / "flight.yaml";
    if (!fs::is_regular_file(inside, ec)) {
      throw Error(FileErrorMessage(given_path,
                                   "is a folder without a flight.yaml (give the "
                                   "flight manifest's path)"));
    }
    path = inside.string();
  }
  if (!fs::is_regular_file(path, ec))
    throw Error(FileErrorMessage(path, "flight manifest not found"));
  const std::string text = ReadWholeFile(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(FileErrorMessage(
        path, "line " + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg));
  }
  if (!root.IsMap()) throw Error(FileErrorMessage(path, "not a flight manifest (not a YAML map)"));

  FlightManifest m;
  const fs::path folder = detail::AbsoluteFolderOf(path);
  m.manifest_path = (fs::absolute(fs::path(path), ec)).lexically_normal().string();
  const ManifestParser p(path, folder);
  try {
    p.CheckKeys(root, "",
                {"boresight_flight", "name", "lidar", "trajectory", "time",
                 "initial_body_from_lidar", "production_body_from_lidar"});
    p.Read(root, "boresight_flight", "boresight_flight", "an integer", true, &m.schema_version);
    if (m.schema_version != kFlightManifestSchemaVersion) {
      p.Fail(ManifestParser::Line(root["boresight_flight"]), "boresight_flight",
             "schema version " + std::to_string(m.schema_version) +
                 " is not supported (this version of boresight reads " +
                 std::to_string(kFlightManifestSchemaVersion) + ")");
    }
    m.name = p.ReadString(root, "name", "name", false);

    const YAML::Node lidar = p.Map(root, "lidar", "lidar", true,
                                   {"path", "paths", "format", "model", "calibration_xml",
                                    "return_mode", "crs", "time_field", "time_system", "topic"});
    m.lidar.format = p.ReadString(lidar, "format", "lidar.format", true);
    p.CheckOneOf(lidar, "format", "lidar.format", m.lidar.format, ManifestLidarFormats());
    const bool las = m.lidar.format == "las";
    if (las) m.lidar.model = kOtherLidarModel;
    m.lidar.model = p.ReadString(lidar, "model", "lidar.model", false, m.lidar.model);
    std::vector<std::string> models = LidarModels();
    if (las) models.push_back(kOtherLidarModel);
    p.CheckOneOf(lidar, "model", "lidar.model", m.lidar.model, models);
    m.lidar.return_mode =
        p.ReadString(lidar, "return_mode", "lidar.return_mode", false, m.lidar.return_mode);
    m.lidar.time_field =
        p.ReadString(lidar, "time_field", "lidar.time_field", false, m.lidar.time_field);
    if (m.lidar.time_field.empty()) m.lidar.time_field = "auto";
    m.lidar.time_system =
        p.ReadString(lidar, "time_system", "lidar.time_system", false, m.lidar.time_system);
    p.CheckOneOf(lidar, "time_system", "lidar.time_system", m.lidar.time_system,
                 {"unix", "gps-sow"});
    m.lidar.topic = p.ReadString(lidar, "topic", "lidar.topic", false);
    if (!las) {
      for (const char* key : {"paths", "crs"}) {
        if (lidar[key].IsDefined()) {
          p.Fail(ManifestParser::Line(lidar[key]), std::string("lidar.") + key,
                 "is only for lidar.format: las");
        }
      }
      if (root["production_body_from_lidar"].IsDefined()) {
        p.Fail(ManifestParser::Line(root["production_body_from_lidar"]),
               "production_body_from_lidar", "is only for lidar.format: las");
      }
    }
    if (las && lidar["paths"].IsDefined()) {
      const YAML::Node list = lidar["paths"];
      if (lidar["path"].IsDefined()) {
        p.Fail(ManifestParser::Line(list), "lidar.paths",
               "give lidar.path or lidar.paths, not both");
      }
      if (!list.IsSequence() || list.size() == 0) {
        p.Fail(ManifestParser::Line(list), "lidar.paths", "must be a list of one or more files");
      }
      for (std::size_t i = 0; i < list.size(); ++i) {
        YAML::Node holder;
        holder["path"] = list[i];
        m.lidar.paths.push_back(
            p.ReadExistingPath(holder, "path", "lidar.paths[" + std::to_string(i) + "]", true));
      }
      m.lidar.path = m.lidar.paths.front();
    } else {
      m.lidar.path = p.ReadExistingPath(
          lidar, "path", "lidar.path", true,
          /*allow_folder=*/m.lidar.format == "pcd-sweeps" || m.lidar.format == "ros2-bag");
      if (las) m.lidar.paths = {m.lidar.path};
    }
    m.lidar.crs = p.ReadString(lidar, "crs", "lidar.crs", false);
    int epsg = 0;
    if (!m.lidar.crs.empty() && !Crs::ParseEpsgText(m.lidar.crs, &epsg)) {
      p.Fail(ManifestParser::Line(lidar["crs"]), "lidar.crs",
             "'" + m.lidar.crs + "' is not of the form EPSG:NNNNN");
    }
    if (epsg != 0 && !Crs::IsSupportedEpsg(epsg)) {
      p.Fail(ManifestParser::Line(lidar["crs"]), "lidar.crs",
             m.lidar.crs +
                 " is not supported (WGS 84 UTM EPSG:326zz/327zz, geographic 4326 "
                 "and 4979, ECEF 4978)");
    }
    m.lidar.calibration_xml =
        p.ReadExistingPath(lidar, "calibration_xml", "lidar.calibration_xml", false);
    if (las) {
      const YAML::Node production =
          p.Map(root, "production_body_from_lidar", "production_body_from_lidar", true,
                {"roll_deg", "pitch_deg", "yaw_deg", "x_m", "y_m", "z_m", "lidar_time_offset_s"});
      for (int i = 0; i < 6; ++i) {
        const std::string name = Extrinsics::ParameterName(i);
        const std::string key = "production_body_from_lidar." + name;
        p.Read(production, name, key, "a number", false, &m.production_body_from_lidar[i]);
        const std::string problem = InitialExtrinsicProblem(i, m.production_body_from_lidar[i]);
        if (!problem.empty()) p.Fail(ManifestParser::Line(production[name]), key, problem);
      }
      p.Read(production, "lidar_time_offset_s", "production_body_from_lidar.lidar_time_offset_s",
             "a number", false, &m.production_lidar_time_offset_s);
      if (!std::isfinite(m.production_lidar_time_offset_s)) {
        p.Fail(ManifestParser::Line(production["lidar_time_offset_s"]),
               "production_body_from_lidar.lidar_time_offset_s", "must be finite");
      }
      // Defaults of the calibration's start: what the strips were made with.
      m.lidar_time_offset_s = m.production_lidar_time_offset_s;
      m.initial_body_from_lidar = m.production_body_from_lidar;
    }

    const YAML::Node trajectory = p.Map(
        root, "trajectory", "trajectory", true,
        {"path", "format", "position_error_sigma_m", "position_error_correlation_time_s", "origin",
         "time_system", "utc_offset_h", "topic", "orientation_topic", "parent_frame", "child_frame",
         "preset", "columns", "time_type", "angle_units", "skip_lines", "crs"});
    p.Read(trajectory, "position_error_sigma_m", "trajectory.position_error_sigma_m", "a number",
           false, &m.trajectory.position_error_sigma_m);
    if (trajectory["position_error_sigma_m"].IsDefined() &&
        !(m.trajectory.position_error_sigma_m >= 0 && m.trajectory.position_error_sigma_m < 10)) {
      p.Fail(ManifestParser::Line(trajectory["position_error_sigma_m"]),
             "trajectory.position_error_sigma_m", "must be >= 0 and below 10 m");
    }
    p.Read(trajectory, "position_error_correlation_time_s",
           "trajectory.position_error_correlation_time_s", "a number", false,
           &m.trajectory.position_error_correlation_time_s);
    if (trajectory["position_error_correlation_time_s"].IsDefined() &&
        !(m.trajectory.position_error_correlation_time_s > 0 &&
          std::isfinite(m.trajectory.position_error_correlation_time_s))) {
      p.Fail(ManifestParser::Line(trajectory["position_error_correlation_time_s"]),
             "trajectory.position_error_correlation_time_s", "must be a time > 0 s");
    }
    m.trajectory.format = p.ReadString(trajectory, "format", "trajectory.format", true);
    p.CheckOneOf(trajectory, "format", "trajectory.format", m.trajectory.format,
                 TrajectoryFormats());
    m.trajectory.path = p.ReadExistingPath(trajectory, "path", "trajectory.path", true,
                                           /*allow_folder=*/m.trajectory.format == "ros2-bag");
    const bool pose_file = m.trajectory.format == "pose-text" ||
                           m.trajectory.format == "pose-3x4-text" ||
                           m.trajectory.format == "ros1-bag" || m.trajectory.format == "ros2-bag";
    m.trajectory.topic = p.ReadString(trajectory, "topic", "trajectory.topic", false);
    m.trajectory.orientation_topic =
        p.ReadString(trajectory, "orientation_topic", "trajectory.orientation_topic", false);
    m.trajectory.parent_frame =
        p.ReadString(trajectory, "parent_frame", "trajectory.parent_frame", false);
    m.trajectory.child_frame =
        p.ReadString(trajectory, "child_frame", "trajectory.child_frame", false);
    const YAML::Node origin = p.Map(trajectory, "origin", "trajectory.origin", false,
                                    {"latitude_deg", "longitude_deg", "height_m"});
    if (origin.IsDefined() && !origin.IsNull()) {
      if (!pose_file) {
        p.Fail(
            ManifestParser::Line(origin), "trajectory.origin",
            "is only for pose files and bags (pose-text, pose-3x4-text, ros1-bag, ros2-bag): a " +
                m.trajectory.format + " trajectory is geodetic");
      }
      m.trajectory.has_origin = true;
      p.Read(origin, "latitude_deg", "trajectory.origin.latitude_deg", "a number", true,
             &m.trajectory.origin_latitude_deg);
      p.Read(origin, "longitude_deg", "trajectory.origin.longitude_deg", "a number", true,
             &m.trajectory.origin_longitude_deg);
      p.Read(origin, "height_m", "trajectory.origin.height_m", "a number", true,
             &m.trajectory.origin_height_m);
      if (!(std::fabs(m.trajectory.origin_latitude_deg) <= 90.0)) {
        p.Fail(ManifestParser::Line(origin["latitude_deg"]), "trajectory.origin.latitude_deg",
               "must be within -90..90 deg");
      }
      if (!(std::fabs(m.trajectory.origin_longitude_deg) <= 360.0)) {
        p.Fail(ManifestParser::Line(origin["longitude_deg"]), "trajectory.origin.longitude_deg",
               "must be within -360..360 deg");
      }
      if (!(std::fabs(m.trajectory.origin_height_m) < 1.0e5)) {
        p.Fail(ManifestParser::Line(origin["height_m"]), "trajectory.origin.height_m",
               "must be an ellipsoidal height within +-100 km");
      }
    } else if (pose_file) {
      p.Fail(ManifestParser::Line(trajectory), "trajectory.origin",
             "is missing: a " + m.trajectory.format +
                 " trajectory is in a local frame and needs its geodetic origin "
                 "({latitude_deg, longitude_deg, height_m})");
    }
    m.trajectory.time_system = p.ReadString(trajectory, "time_system", "trajectory.time_system",
                                            false, m.trajectory.time_system);
    p.CheckOneOf(trajectory, "time_system", "trajectory.time_system", m.trajectory.time_system,
                 {"unix", "gps-sow"});
    p.Read(trajectory, "utc_offset_h", "trajectory.utc_offset_h", "a number", false,
           &m.trajectory.utc_offset_h);
    if (!(std::fabs(m.trajectory.utc_offset_h) <= 14.0)) {
      p.Fail(ManifestParser::Line(trajectory["utc_offset_h"]), "trajectory.utc_offset_h",
             "must be within -14..14 h");
    }
    AsciiColumnMap& ascii = m.trajectory.ascii;
    if (m.trajectory.format != "ascii") {
      for (const char* key :
           {"preset", "columns", "time_type", "angle_units", "skip_lines", "crs"}) {
        if (trajectory[key].IsDefined()) {
          p.Fail(ManifestParser::Line(trajectory[key]), std::string("trajectory.") + key,
                 "is only for trajectory.format: ascii");
        }
      }
    } else {
      const std::string preset = p.ReadString(trajectory, "preset", "trajectory.preset", false);
      if (!preset.empty() && !AsciiColumnMap::FromPreset(preset, &ascii)) {
        std::string names;
        for (const std::string& n : AsciiColumnMap::PresetNames()) {
          names += (names.empty() ? "" : ", ") + n;
        }
        p.Fail(ManifestParser::Line(trajectory["preset"]), "trajectory.preset",
               "'" + preset + "' is not one of: " + names);
      }
      const YAML::Node columns =
          p.Map(trajectory, "columns", "trajectory.columns", preset.empty(),
                {"time", "week", "latitude", "longitude", "easting", "northing", "height", "roll",
                 "pitch", "heading", "north_velocity", "east_velocity", "up_velocity"});
      if (ascii.columns_by_header_names && columns.IsDefined() && !columns.IsNull()) {
        p.Fail(ManifestParser::Line(columns), "trajectory.columns",
               "is not used with the " + preset +
                   " preset, which finds the columns by the names in the file's header line");
      }
      if (columns.IsDefined() && !columns.IsNull()) ascii.expected_names.clear();
      for (const auto& [name, column] :
           std::vector<std::pair<const char*, int*>>{{"time", &ascii.time},
                                                     {"week", &ascii.week},
                                                     {"latitude", &ascii.latitude},
                                                     {"longitude", &ascii.longitude},
                                                     {"easting", &ascii.easting},
                                                     {"northing", &ascii.northing},
                                                     {"height", &ascii.height},
                                                     {"roll", &ascii.roll},
                                                     {"pitch", &ascii.pitch},
                                                     {"heading", &ascii.heading},
                                                     {"north_velocity", &ascii.north_velocity},
                                                     {"east_velocity", &ascii.east_velocity},
                                                     {"up_velocity", &ascii.up_velocity}}) {
        p.Read(columns, name, std::string("trajectory.columns.") + name, "a column number (from 1)",
               false, column);
      }
      const std::string time_type = p.ReadString(trajectory, "time_type", "trajectory.time_type",
                                                 false, AsciiColumnMap::ToString(ascii.time_type));
      if (!AsciiColumnMap::TimeTypeFromString(time_type, &ascii.time_type)) {
        p.Fail(ManifestParser::Line(trajectory["time_type"]), "trajectory.time_type",
               "'" + time_type + "' is not one of: gps-sow, gps-week-sow, utc-sow, unix");
      }
      const std::string units = p.ReadString(trajectory, "angle_units", "trajectory.angle_units",
                                             false, ascii.radians ? "rad" : "deg");
      p.CheckOneOf(trajectory, "angle_units", "trajectory.angle_units", units, {"deg", "rad"});
      ascii.radians = units == "rad";
      if (trajectory["skip_lines"].IsDefined() && trajectory["skip_lines"].IsScalar() &&
          trajectory["skip_lines"].Scalar() == "auto") {
        ascii.skip_header_lines = true;
      } else {
        p.Read(trajectory, "skip_lines", "trajectory.skip_lines", "an integer or auto", false,
               &ascii.skip_lines);
      }
      const std::string crs = p.ReadString(trajectory, "crs", "trajectory.crs", false);
      if (!crs.empty() && !Crs::ParseEpsgText(crs, &ascii.epsg)) {
        p.Fail(ManifestParser::Line(trajectory["crs"]), "trajectory.crs",
               "'" + crs + "' is not of the form EPSG:NNNNN");
      }
      const std::string problem = ascii.Problem();
      if (!problem.empty()) {
        p.Fail(ManifestParser::Line(columns.IsMap() ? columns : trajectory), "trajectory.columns",
               problem);
      }
    }

    const YAML::Node time =
        p.Map(root, "time", "time", false, {"leap_seconds", "lidar_time_offset_s"});
    p.Read(time, "leap_seconds", "time.leap_seconds", "an integer", false, &m.leap_seconds);
    if (m.leap_seconds < 0 || m.leap_seconds > 100) {
      p.Fail(
          ManifestParser::Line(time["leap_seconds"]), "time.leap_seconds",
          std::to_string(m.leap_seconds) + " is not a plausible GPS - UTC offset (18 since 2017)");
    }
    m.trajectory.leap_seconds = m.leap_seconds;
    m.trajectory.ascii.leap_seconds = m.leap_seconds;
    p.Read(time, "lidar_time_offset_s", "time.lidar_time_offset_s", "a number", false,
           &m.lidar_time_offset_s);
    if (!std::isfinite(m.lidar_time_offset_s)) {
      p.Fail(ManifestParser::Line(time["lidar_time_offset_s"]), "time.lidar_time_offset_s",
             "must be finite");
    }

    const YAML::Node extrinsics =
        p.Map(root, "initial_body_from_lidar", "initial_body_from_lidar", false,
              {"roll_deg", "pitch_deg", "yaw_deg", "x_m", "y_m", "z_m"});
    for (int i = 0; i < 6; ++i) {
      const std::string name = Extrinsics::ParameterName(i);
      const std::string key = "initial_body_from_lidar." + name;
      p.Read(extrinsics, name, key, "a number", false, &m.initial_body_from_lidar[i]);
      const std::string problem = InitialExtrinsicProblem(i, m.initial_body_from_lidar[i]);
      if (!problem.empty()) p.Fail(ManifestParser::Line(extrinsics[name]), key, problem);
    }
  } catch (const YAML::Exception& e) {
    throw Error(FileErrorMessage(path, "line " + std::to_string(e.mark.line + 1) + ": " + e.msg));
  }
  return m;
}

}  // namespace boresight

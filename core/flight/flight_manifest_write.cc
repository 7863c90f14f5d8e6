#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/flight/flight_manifest.h"
#include "core/flight/flight_manifest_paths.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace fs = std::filesystem;
namespace {

// Path as written into a manifest in `folder`: relative when inside it.
std::string PathForManifest(const std::string& path, const fs::path& source_folder,
                            const fs::path& folder) {
  if (path.empty()) return path;
  fs::path p(path);
  if (p.is_relative()) {
    if (source_folder.empty()) return path;
    p = source_folder / p;
  }
  p = p.lexically_normal();
  const fs::path relative = p.lexically_relative(folder);
  if (!relative.empty() && *relative.begin() != "..") return relative.generic_string();
  return p.string();
}

// The same columns, header handling and CRS (what a preset fixes).
bool SameColumns(const AsciiColumnMap& a, const AsciiColumnMap& b) {
  return a.time == b.time && a.week == b.week && a.latitude == b.latitude &&
         a.longitude == b.longitude && a.easting == b.easting && a.northing == b.northing &&
         a.height == b.height && a.roll == b.roll && a.pitch == b.pitch && a.heading == b.heading &&
         a.north_velocity == b.north_velocity && a.east_velocity == b.east_velocity &&
         a.up_velocity == b.up_velocity && a.skip_lines == b.skip_lines &&
         a.skip_header_lines == b.skip_header_lines && a.epsg == b.epsg &&
         a.expected_names == b.expected_names;
}

}  // namespace

void SaveFlightManifest(const FlightManifest& m, const std::string& path) {
  const fs::path folder = detail::AbsoluteFolderOf(path);
  const fs::path source_folder =
      m.manifest_path.empty() ? fs::path() : detail::AbsoluteFolderOf(m.manifest_path);
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "boresight_flight" << YAML::Value << m.schema_version;
  out << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << m.name;
  out << YAML::Key << "lidar" << YAML::Value << YAML::BeginMap;
  if (m.lidar.format == "las" && m.lidar.paths.size() > 1) {
    out << YAML::Key << "paths" << YAML::Value << YAML::BeginSeq;
    for (const std::string& strip : m.lidar.paths) {
      out << PathForManifest(strip, source_folder, folder);
    }
    out << YAML::EndSeq;
  } else {
    out << YAML::Key << "path" << YAML::Value
        << PathForManifest(m.lidar.path, source_folder, folder);
  }
  out << YAML::Key << "format" << YAML::Value << m.lidar.format;
  if (!m.lidar.crs.empty()) out << YAML::Key << "crs" << YAML::Value << m.lidar.crs;
  out << YAML::Key << "model" << YAML::Value << m.lidar.model;
  out << YAML::Key << "calibration_xml" << YAML::Value << YAML::DoubleQuoted
      << PathForManifest(m.lidar.calibration_xml, source_folder, folder);
  out << YAML::Key << "return_mode" << YAML::Value << m.lidar.return_mode;
  if (m.lidar.time_field != "auto" && !m.lidar.time_field.empty()) {
    out << YAML::Key << "time_field" << YAML::Value << m.lidar.time_field;
  }
  if (m.lidar.format != "velodyne-pcap" || m.lidar.time_system != "unix") {
    out << YAML::Key << "time_system" << YAML::Value << m.lidar.time_system;
  }
  if (!m.lidar.topic.empty()) out << YAML::Key << "topic" << YAML::Value << m.lidar.topic;
  out << YAML::EndMap;
  out << YAML::Key << "trajectory" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "path" << YAML::Value
      << PathForManifest(m.trajectory.path, source_folder, folder);
  out << YAML::Key << "format" << YAML::Value << m.trajectory.format;
  if (m.trajectory.position_error_sigma_m >= 0) {
    out << YAML::Key << "position_error_sigma_m" << YAML::Value
        << m.trajectory.position_error_sigma_m;
  }
  if (m.trajectory.format == "ascii") {
    const AsciiColumnMap& a = m.trajectory.ascii;
    if (!a.preset.empty()) out << YAML::Key << "preset" << YAML::Value << a.preset;
  }
  // A map that is its preset unchanged is written as the preset alone, so that reading it
  // back keeps the preset's check of the file's column line.
  AsciiColumnMap preset_map;
  preset_map.leap_seconds = m.trajectory.ascii.leap_seconds;
  const bool plain_preset = !m.trajectory.ascii.preset.empty() &&
                            AsciiColumnMap::FromPreset(m.trajectory.ascii.preset, &preset_map) &&
                            SameColumns(m.trajectory.ascii, preset_map);
  if (m.trajectory.format == "ascii" && !m.trajectory.ascii.columns_by_header_names &&
      !plain_preset) {
    const AsciiColumnMap& a = m.trajectory.ascii;
    out << YAML::Key << "columns" << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (const auto& [name, column] :
         std::vector<std::pair<const char*, int>>{{"time", a.time},
                                                  {"week", a.week},
                                                  {"latitude", a.latitude},
                                                  {"longitude", a.longitude},
                                                  {"easting", a.easting},
                                                  {"northing", a.northing},
                                                  {"height", a.height},
                                                  {"roll", a.roll},
                                                  {"pitch", a.pitch},
                                                  {"heading", a.heading},
                                                  {"north_velocity", a.north_velocity},
                                                  {"east_velocity", a.east_velocity},
                                                  {"up_velocity", a.up_velocity}}) {
      if (column > 0) out << YAML::Key << name << YAML::Value << column;
    }
    out << YAML::EndMap;
    if (a.skip_header_lines) {
      out << YAML::Key << "skip_lines" << YAML::Value << "auto";
    } else {
      out << YAML::Key << "skip_lines" << YAML::Value << a.skip_lines;
    }
    if (a.epsg != 0) out << YAML::Key << "crs" << YAML::Value << "EPSG:" + std::to_string(a.epsg);
  }
  if (m.trajectory.format == "ascii") {
    const AsciiColumnMap& a = m.trajectory.ascii;
    out << YAML::Key << "time_type" << YAML::Value << AsciiColumnMap::ToString(a.time_type);
    out << YAML::Key << "angle_units" << YAML::Value << (a.radians ? "rad" : "deg");
  }
  if (m.trajectory.position_error_correlation_time_s > 0) {
    out << YAML::Key << "position_error_correlation_time_s" << YAML::Value
        << m.trajectory.position_error_correlation_time_s;
  }
  if (m.trajectory.has_origin) {
    out << YAML::Key << "origin" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "latitude_deg" << YAML::Value << m.trajectory.origin_latitude_deg;
    out << YAML::Key << "longitude_deg" << YAML::Value << m.trajectory.origin_longitude_deg;
    out << YAML::Key << "height_m" << YAML::Value << m.trajectory.origin_height_m;
    out << YAML::EndMap;
    out << YAML::Key << "time_system" << YAML::Value << m.trajectory.time_system;
    if (m.trajectory.utc_offset_h != 0.0) {
      out << YAML::Key << "utc_offset_h" << YAML::Value << m.trajectory.utc_offset_h;
    }
  }
  if (!m.trajectory.topic.empty()) {
    out << YAML::Key << "topic" << YAML::Value << m.trajectory.topic;
  }
  if (!m.trajectory.orientation_topic.empty()) {
    out << YAML::Key << "orientation_topic" << YAML::Value << m.trajectory.orientation_topic;
  }
  if (!m.trajectory.parent_frame.empty()) {
    out << YAML::Key << "parent_frame" << YAML::Value << m.trajectory.parent_frame;
    out << YAML::Key << "child_frame" << YAML::Value << m.trajectory.child_frame;
  }
  out << YAML::EndMap;
  out << YAML::Key << "time" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "leap_seconds" << YAML::Value << m.leap_seconds;
  out << YAML::Key << "lidar_time_offset_s" << YAML::Value << m.lidar_time_offset_s;
  out << YAML::EndMap;
  out << YAML::Key << "initial_body_from_lidar" << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (int i = 0; i < 6; ++i) {
    out << YAML::Key << Extrinsics::ParameterName(i) << YAML::Value << m.initial_body_from_lidar[i];
  }
  out << YAML::EndMap;
  if (m.lidar.format == "las") {
    out << YAML::Key << "production_body_from_lidar" << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (int i = 0; i < 6; ++i) {
      out << YAML::Key << Extrinsics::ParameterName(i) << YAML::Value
          << m.production_body_from_lidar[i];
    }
    out << YAML::Key << "lidar_time_offset_s" << YAML::Value << m.production_lidar_time_offset_s;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (!out.good())
    throw Error(FileErrorMessage(path, "cannot encode manifest: " + out.GetLastError()));
  WriteFileAtomically(path, std::string(out.c_str()) + "\n");
}

}  // namespace boresight

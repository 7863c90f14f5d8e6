// The beam split (a description of sub-clouds, no copies), and the provenance of a flight's
// files. One round's planes (DetectRoundPlanes, RefitRoundPlanes) are in pipeline_planes.cc.
#include <algorithm>
#include <filesystem>

#include "core/flight/flight.h"
#include "core/lidar/velodyne_packet.h"
#include "core/pipeline/pipeline.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

void AddInput(const std::string& role, const std::string& path, const std::atomic<bool>* stop,
              std::vector<InputFile>* inputs) {
  if (path.empty()) return;
  InputFile f;
  f.role = role;
  f.path = path;
  std::error_code ec;
  f.size_bytes = std::filesystem::file_size(path, ec);
  if (ec) return;
  f.sha256 = Sha256OfFile(path, stop);
  inputs->push_back(f);
}

}  // namespace

std::vector<InputFile> FlightInputs(const FlightManifest& manifest, const std::atomic<bool>* stop) {
  std::vector<InputFile> inputs;
  AddInput("manifest", manifest.manifest_path, stop, &inputs);
  if (manifest.lidar.paths.size() > 1) {
    for (const std::string& strip : manifest.lidar.paths) AddInput("lidar", strip, stop, &inputs);
  } else {
    AddInput("lidar", manifest.lidar.path, stop, &inputs);
  }
  AddInput("trajectory", manifest.trajectory.path, stop, &inputs);
  AddInput("calibration_xml", manifest.lidar.calibration_xml, stop, &inputs);
  return inputs;
}

std::vector<InputFile> FlightInputs(const Flight& flight) { return FlightInputs(flight.manifest); }

BeamSplit SplitByBeam(const std::vector<LineCloud>& clouds, int groups) {
  if (groups < 1) throw Error("beam groups must be at least 1, got " + std::to_string(groups));
  int max_laser = 0;
  for (const LineCloud& c : clouds)
    for (const PosedPoint& p : c.points) max_laser = std::max<int>(max_laser, p.laser_id);
  const int lasers = max_laser + 1;
  BeamSplit split;
  split.groups = groups;
  split.group_of_laser.assign(lasers, 0);
  if (lasers <= 16) {
    std::vector<int> order(lasers);
    for (int i = 0; i < lasers; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [](int a, int b) {
      return DefaultVerticalAngleDeg(VelodyneModel::kVlp16, a) <
             DefaultVerticalAngleDeg(VelodyneModel::kVlp16, b);
    });
    for (int rank = 0; rank < lasers; ++rank) {
      split.group_of_laser[order[rank]] = rank * groups / lasers;
    }
  } else {
    for (int i = 0; i < lasers; ++i) split.group_of_laser[i] = i * groups / lasers;
  }
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    std::vector<std::size_t> count(groups, 0);
    for (const PosedPoint& p : clouds[c].points) ++count[split.group_of_laser[p.laser_id]];
    for (int g = 0; g < groups; ++g) {
      if (count[g] == 0) continue;
      split.flight_line_of.push_back(clouds[c].line.id);
      split.beam_group_of.push_back(g);
      split.cloud_of.push_back(c);
      split.point_count.push_back(count[g]);
    }
  }
  return split;
}

std::vector<std::uint32_t> BeamSplit::PointIndices(const std::vector<LineCloud>& clouds,
                                                   int id) const {
  if (id < 0 || id >= static_cast<int>(size())) {
    throw Error("no beam-group cloud " + std::to_string(id));
  }
  const std::size_t k = static_cast<std::size_t>(id);
  if (cloud_of[k] >= clouds.size() || clouds[cloud_of[k]].line.id != flight_line_of[k]) {
    throw Error("beam-group cloud " + std::to_string(id) + ": the clouds are not those split");
  }
  const std::vector<PosedPoint>& points = clouds[cloud_of[k]].points;
  std::vector<std::uint32_t> indices;
  indices.reserve(point_count[k]);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t laser = points[i].laser_id;
    if (laser < group_of_laser.size() && group_of_laser[laser] == beam_group_of[k]) {
      indices.push_back(static_cast<std::uint32_t>(i));
    }
  }
  if (indices.size() != point_count[k]) {
    throw Error("beam-group cloud " + std::to_string(id) + ": the clouds are not those split");
  }
  return indices;
}

int RoundPlanes::FlightLineOf(int cloud_id) const {
  if (!beam_split) return cloud_id;
  if (cloud_id < 0 || cloud_id >= static_cast<int>(split.flight_line_of.size())) {
    throw Error("no beam-group cloud " + std::to_string(cloud_id));
  }
  return split.flight_line_of[static_cast<std::size_t>(cloud_id)];
}

const std::vector<int>& RoundPlanes::FlightLineMap() const {
  static const std::vector<int> kIdentity;
  return beam_split ? split.flight_line_of : kIdentity;
}

}  // namespace boresight

// Stages the desktop app calls one by one: the beam split and one round's planes as
// RunCalibrationOnClouds finds them, and the provenance of a flight's files.
#include <algorithm>
#include <filesystem>

#include "core/flight/flight.h"
#include "core/lidar/velodyne_packet.h"
#include "core/pipeline/pipeline.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

void AddInput(const std::string& role, const std::string& path, std::vector<InputFile>* inputs) {
  if (path.empty()) return;
  InputFile f;
  f.role = role;
  f.path = path;
  std::error_code ec;
  f.size_bytes = std::filesystem::file_size(path, ec);
  if (ec) return;
  f.sha256 = Sha256OfFile(path);
  inputs->push_back(f);
}

}  // namespace

std::vector<InputFile> FlightInputs(const Flight& flight) {
  std::vector<InputFile> inputs;
  AddInput("manifest", flight.manifest.manifest_path, &inputs);
  AddInput("lidar", flight.manifest.lidar.path, &inputs);
  AddInput("trajectory", flight.manifest.trajectory.path, &inputs);
  AddInput("calibration_xml", flight.manifest.lidar.calibration_xml, &inputs);
  return inputs;
}

BeamSplit SplitByBeam(const std::vector<LineCloud>& clouds, int groups) {
  if (groups < 1) throw Error("beam groups must be at least 1, got " + std::to_string(groups));
  int max_laser = 0;
  for (const LineCloud& c : clouds)
    for (const PosedPoint& p : c.points) max_laser = std::max<int>(max_laser, p.laser_id);
  const int lasers = max_laser + 1;
  std::vector<int> group_of_laser(lasers, 0);
  if (lasers <= 16) {
    std::vector<int> order(lasers);
    for (int i = 0; i < lasers; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [](int a, int b) {
      return DefaultVerticalAngleDeg(VelodyneModel::kVlp16, a) <
             DefaultVerticalAngleDeg(VelodyneModel::kVlp16, b);
    });
    for (int rank = 0; rank < lasers; ++rank) group_of_laser[order[rank]] = rank * groups / lasers;
  } else {
    for (int i = 0; i < lasers; ++i) group_of_laser[i] = i * groups / lasers;
  }
  BeamSplit split;
  for (const LineCloud& c : clouds) {
    std::vector<LineCloud> parts(groups);
    std::vector<std::vector<std::uint32_t>> sources(groups);
    for (int g = 0; g < groups; ++g) {
      parts[g].line = c.line;
      parts[g].raw_point_count = 0;
    }
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const int g = group_of_laser[c.points[i].laser_id];
      parts[g].points.push_back(c.points[i]);
      sources[g].push_back(static_cast<std::uint32_t>(i));
    }
    for (int g = 0; g < groups; ++g) {
      if (parts[g].points.empty()) continue;
      parts[g].line.id = static_cast<int>(split.clouds.size());
      parts[g].raw_point_count = parts[g].points.size();
      split.flight_line_of.push_back(c.line.id);
      split.beam_group_of.push_back(g);
      split.source_index.push_back(std::move(sources[g]));
      split.clouds.push_back(std::move(parts[g]));
    }
  }
  return split;
}

int RoundPlanes::FlightLineOf(int cloud_id) const {
  if (!beam_split) return cloud_id;
  if (cloud_id < 0 || cloud_id >= static_cast<int>(split.flight_line_of.size())) {
    throw Error("no beam-group cloud " + std::to_string(cloud_id));
  }
  return split.flight_line_of[static_cast<std::size_t>(cloud_id)];
}

RoundPlanes DetectRoundPlanes(const std::vector<LineCloud>& clouds, const Extrinsics& extrinsics,
                              const PipelineOptions& options, int round,
                              const ManualAssociations& manual, ProgressSink* progress) {
  options.Check();
  if (round < 0) throw Error("round must be 0 or more, got " + std::to_string(round));
  RoundPlanes out;
  // As RunCalibrationOnClouds: split by beam only without manual decisions (they name planes
  // of whole lines) and in the rounds that split.
  out.beam_split = options.beam_groups > 1 && manual.empty() &&
                   (options.beam_group_rounds == 0 || round < options.beam_group_rounds);
  if (out.beam_split) out.split = SplitByBeam(clouds, options.beam_groups);
  out.detection = options.planes;
  out.association_options = options.association;
  if (round == 0) {
    out.detection.distance_threshold_m *= options.initial_detection_factor;
    out.detection.max_rms_m *= options.initial_detection_factor;
    out.association_options.max_normal_angle_deg = std::min(
        45.0, out.association_options.max_normal_angle_deg * options.initial_association_factor);
    out.association_options.max_distance_m *= options.initial_association_factor;
    out.association_options.extent_margin_m *= options.initial_association_factor;
  }
  out.detections = DetectPlanesInLines(out.beam_split ? out.split.clouds : clouds, extrinsics,
                                       out.detection, progress);
  out.planes = AllPlanes(out.detections);
  if (progress != nullptr) progress->Update("associating planes", -1);
  out.association = AssociatePlanes(out.planes, out.association_options, manual);
  return out;
}

}  // namespace boresight

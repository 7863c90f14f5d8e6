// One round's planes: detection per line or per beam group (DetectRoundPlanes, the
// controller's FindRoundPlanes) and the refit of the last round's (RefitRoundPlanes).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/pipeline/pipeline.h"
#include "core/pipeline/pipeline_internal.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace boresight {
namespace {

using detail::CloudOfLine;
using detail::FindRoundPlanes;
using detail::Stopwatch;

// Runs detect(k, &scratch) for k in [0, count), `requested_threads` at a time (0: one per
// core, at most 4), results in order
// (deterministic); each thread reuses one scratch vector of georeferenced points.
template <typename Detect>
std::vector<PlaneDetectionResult> DetectInParallel(std::size_t count, int requested_threads,
                                                   ProgressSink* progress, const Detect& detect) {
  std::vector<PlaneDetectionResult> out(count);
  std::vector<std::vector<Eigen::Vector3d>> points(ParallelThreads(requested_threads));
  ForEachInParallel(count, requested_threads, [&](std::size_t l, std::size_t thread) {
    if (progress != nullptr) {
      if (progress->IsCancelRequested()) throw Cancelled{};
      progress->Update("detecting planes", static_cast<double>(l) / count);
    }
    out[l] = detect(l, &points[thread]);
  });
  return out;
}

// GeoreferenceLine on the points `indices` of `cloud` (the same arithmetic, so the same bits).
void GeoreferenceSubset(const LineCloud& cloud, const std::vector<std::uint32_t>& indices,
                        const Rigid3d& body_from_lidar,
                        std::vector<Eigen::Vector3d>* points_in_local_m) {
  points_in_local_m->resize(indices.size());
  const Eigen::Matrix3d r = body_from_lidar.rotation;
  const Eigen::Vector3d t = body_from_lidar.translation;
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const PosedPoint& p = cloud.points[indices[k]];
    (*points_in_local_m)[k] = p.local_from_body_rotation.toRotationMatrix() *
                                  (r * p.point_in_lidar_m.cast<double>() + t) +
                              p.local_from_body_translation_m.vector();
  }
}

}  // namespace

std::vector<PlaneDetectionResult> DetectPlanesInLines(const std::vector<LineCloud>& clouds,
                                                      const Extrinsics& extrinsics,
                                                      const PlaneDetectionOptions& options,
                                                      ProgressSink* progress) {
  options.Check();
  const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
  return DetectInParallel(clouds.size(), options.threads, progress,
                          [&](std::size_t l, std::vector<Eigen::Vector3d>* points) {
                            GeoreferenceLine(clouds[l], body_from_lidar, points);
                            return DetectPlanes(*points, clouds[l].line.id, options, progress);
                          });
}

std::vector<PlaneDetectionResult> DetectPlanesInBeamGroups(const std::vector<LineCloud>& clouds,
                                                           const BeamSplit& split,
                                                           const Extrinsics& extrinsics,
                                                           const PlaneDetectionOptions& options,
                                                           ProgressSink* progress) {
  options.Check();
  const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
  return DetectInParallel(
      split.size(), options.threads, progress,
      [&](std::size_t k, std::vector<Eigen::Vector3d>* points) {
        const int id = static_cast<int>(k);
        const std::vector<std::uint32_t> indices = split.PointIndices(clouds, id);
        GeoreferenceSubset(clouds[split.cloud_of[k]], indices, body_from_lidar, points);
        PlaneDetectionResult result = DetectPlanes(*points, id, options, progress);
        // From the sub-cloud's points to the flight line's (ascending stays ascending).
        for (DetectedPlane& plane : result.planes) {
          for (std::uint32_t& i : plane.point_indices) i = indices[i];
        }
        return result;
      });
}

std::vector<DetectedPlane> AllPlanes(const std::vector<PlaneDetectionResult>& detections) {
  std::vector<DetectedPlane> all;
  for (const auto& d : detections) all.insert(all.end(), d.planes.begin(), d.planes.end());
  return all;
}

namespace detail {

bool BeamSplitInRound(const PipelineOptions& options, int round, bool split_allowed) {
  return split_allowed && options.beam_groups > 1 &&
         (options.beam_group_rounds == 0 || round < options.beam_group_rounds);
}

RoundPlanes FindRoundPlanes(const std::vector<LineCloud>& clouds, const Extrinsics& extrinsics,
                            const PipelineOptions& options, int round, bool split_allowed,
                            ManualAssociations* manual, const std::vector<DetectedPlane>* previous,
                            ProgressSink* progress) {
  Stopwatch detect_watch;
  RoundPlanes out;
  out.beam_split = BeamSplitInRound(options, round, split_allowed);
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
  if (out.beam_split) {
    out.split = SplitByBeam(clouds, options.beam_groups);
    out.detections =
        DetectPlanesInBeamGroups(clouds, out.split, extrinsics, out.detection, progress);
    if (options.split_groups_count_flight_lines) {
      out.association_flight_line_of = out.split.flight_line_of;
    }
  } else {
    out.detections = DetectPlanesInLines(clouds, extrinsics, out.detection, progress);
  }
  out.planes = AllPlanes(out.detections);
  out.detect_seconds = detect_watch.Seconds();
  Stopwatch associate_watch;
  if (previous != nullptr && !manual->empty()) {
    *manual = TranslateManualAssociations(*manual, *previous, out.planes);
  }
  if (progress != nullptr) progress->Update("associating planes", -1);
  out.association =
      AssociatePlanes(out.planes, out.association_options, *manual, out.association_flight_line_of);
  out.associate_seconds = associate_watch.Seconds();
  return out;
}

}  // namespace detail

RoundPlanes DetectRoundPlanes(const std::vector<LineCloud>& clouds, const Extrinsics& extrinsics,
                              const PipelineOptions& options, int round,
                              const ManualAssociations& manual, ProgressSink* progress) {
  options.Check();
  if (round < 0) throw Error("round must be 0 or more, got " + std::to_string(round));
  ManualAssociations given = manual;
  return FindRoundPlanes(clouds, extrinsics, options, round, manual.empty(), &given, nullptr,
                         progress);
}

std::optional<RoundPlanes> RefitRoundPlanes(const std::vector<LineCloud>& clouds,
                                            const RoundPlanes& previous,
                                            const Extrinsics& extrinsics, double max_rms_growth_m,
                                            const ManualAssociations& manual) {
  Require(max_rms_growth_m >= 0, "RefitRoundPlanes: max_rms_growth_m must be >= 0");
  Stopwatch refit_watch;
  RoundPlanes out = previous;  // the split, the options and the planes; refitted below
  out.detections.clear();
  // Measured against the detection's RMS, so that refits in a row do not creep.
  if (!previous.refitted) {
    out.detected_rms_m.clear();
    for (const DetectedPlane& p : previous.planes) out.detected_rms_m.push_back(p.rms_m);
  }
  Require(out.detected_rms_m.size() == previous.planes.size(),
          "RefitRoundPlanes: the previous round's planes lack their detected RMS");
  const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
  std::vector<char> kept(out.planes.size(), 0);
  ForEachInParallel(out.planes.size(), previous.detection.threads, [&](std::size_t k, std::size_t) {
    const DetectedPlane& before = previous.planes[k];
    if (before.point_indices.size() < 3) return;
    const LineCloud& cloud = CloudOfLine(clouds, previous.FlightLineOf(before.line_id));
    std::vector<Eigen::Vector3d> x;
    x.reserve(before.point_indices.size());
    for (std::uint32_t i : before.point_indices)
      x.push_back(GeoreferencePoint(cloud.points.at(i), body_from_lidar));
    std::vector<std::uint32_t> all(x.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
    DetectedPlane& after = out.planes[k];
    FitPlane(x, all, &after);
    after.line_id = before.line_id;
    after.plane_index = before.plane_index;
    after.point_indices = before.point_indices;
    kept[k] = after.rms_m <= out.detected_rms_m[k] + max_rms_growth_m &&
              after.rms_m <= previous.detection.max_rms_m;
  });
  for (char k : kept) {
    if (!k) return std::nullopt;
  }
  out.detect_seconds = refit_watch.Seconds();
  out.refitted = true;
  Stopwatch associate_watch;
  out.association =
      AssociatePlanes(out.planes, out.association_options, manual, out.association_flight_line_of);
  out.associate_seconds = associate_watch.Seconds();
  return out;
}

}  // namespace boresight

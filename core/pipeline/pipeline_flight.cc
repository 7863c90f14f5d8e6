// The stages that read a loaded Flight (core/flight/flight.h).
#include <chrono>
#include <filesystem>

#include "core/flight/flight.h"
#include "core/pipeline/pipeline.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

auto TimeOf(const Flight& flight) {
  return [&flight](std::size_t i) { return flight.points[i].time_gps_sow; };
}

}  // namespace

SegmentationResult SegmentFlight(const Flight& flight, const SegmentationOptions& options) {
  SegmentationResult result = SegmentFlightLines(flight.trajectory.records(), options);
  CountPointsPerLine(flight.points.size(), TimeOf(flight), &result.lines);
  return result;
}

std::vector<LineCloud> BuildLineClouds(const Flight& flight, const std::vector<FlightLine>& lines,
                                       const LineCloudOptions& options, ProgressSink* progress) {
  options.Check();
  std::vector<LineCloud> clouds;
  const Rigid3d initial = flight.manifest.initial_body_from_lidar.ToBodyFromLidar();
  for (std::size_t l = 0; l < lines.size(); ++l) {
    if (progress != nullptr) {
      if (progress->IsCancelRequested()) throw Cancelled{};
      progress->Update("building line clouds", static_cast<double>(l) / lines.size());
    }
    const IndexRange range = PointRangeOfLine(flight.points.size(), TimeOf(flight), lines[l]);
    Trajectory::Cursor cursor(flight.trajectory);
    const PoseAtTime pose = [&cursor](double t) { return cursor.LocalFromBodyAt(t); };
    const LidarPoint* base = flight.points.data();
    clouds.push_back(BuildLineCloud(lines[l], base + range.begin, base + range.end, pose, initial,
                                    options, progress));
  }
  return clouds;
}

CalibrationResult RunCalibration(const Flight& flight, const PipelineOptions& options,
                                 const ManualAssociations& manual, CalibrationObserver* observer) {
  options.Check();
  using Clock = std::chrono::steady_clock;
  auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  const std::vector<InputFile> inputs = FlightInputs(flight);

  auto t0 = Clock::now();
  if (observer != nullptr) observer->Update("segmenting flight lines", -1);
  SegmentationResult segmentation = SegmentFlight(flight, options.segmentation);
  std::vector<FlightLine> lines;
  for (const FlightLine& l : segmentation.lines) {
    if (l.point_count > 0) lines.push_back(l);
  }
  const double segment_s = seconds_since(t0);
  if (observer != nullptr) observer->OnLines(lines);
  CalibrationResult result;
  if (lines.size() < 2) {
    result.options = options;
    result.initial = flight.manifest.initial_body_from_lidar;
    result.estimate = result.initial;
    result.lines = segmentation.lines;
    result.inputs = inputs;
    result.flight_name = flight.manifest.name;
    result.message = "the flight has " + std::to_string(lines.size()) +
                     " usable flight lines (steady heading and height, with LiDAR points); at "
                     "least two are needed. Trajectory: " +
                     std::to_string(segmentation.record_count) + " records";
    return result;
  }
  t0 = Clock::now();
  std::vector<LineCloud> clouds = BuildLineClouds(flight, lines, options.line_cloud, observer);
  const double clouds_s = seconds_since(t0);
  result = RunCalibrationOnClouds(clouds, flight.manifest.initial_body_from_lidar, options, manual,
                                  observer);
  result.lines = lines;
  result.inputs = inputs;
  result.flight_name = flight.manifest.name;
  result.timings.insert(result.timings.begin(),
                        {{"segment lines", segment_s}, {"build line clouds", clouds_s}});
  return result;
}

}  // namespace boresight

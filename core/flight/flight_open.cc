// LoadFlight from a manifest path: kept apart from flight.cc so that code loading from its
// own LidarReader does not link the file readers.
#include <chrono>
#include <utility>

#include "core/flight/flight.h"
#include "core/flight/las_lidar_reader.h"

namespace boresight {

Flight LoadFlightWithoutPoints(const std::string& manifest_path, const LoadFlightOptions& options,
                               ProgressSink* progress) {
  options.Check();
  Flight flight;
  flight.manifest = LoadFlightManifest(manifest_path);
  if (progress != nullptr) progress->Update("reading trajectory", 0.0);
  if (progress != nullptr && progress->IsCancelRequested()) throw Cancelled{};
  flight.trajectory = LoadTrajectory(flight.manifest.trajectory, TrajectoryOptionsFor(options));
  if (progress != nullptr && progress->IsCancelRequested()) throw Cancelled{};
  return flight;
}

std::unique_ptr<LidarReader> OpenFlightLidarReader(const FlightManifest& manifest,
                                                   const Trajectory& trajectory,
                                                   const LoadFlightOptions& options) {
  if (manifest.lidar.format != "las") {
    return OpenLidarReader(manifest.lidar.path, LidarReaderOptionsFor(manifest, options));
  }
  LasSourceOptions las;
  las.paths = manifest.lidar.paths;
  if (las.paths.empty()) las.paths.push_back(manifest.lidar.path);
  las.crs = manifest.lidar.crs;
  las.production_body_from_lidar = manifest.production_body_from_lidar.ToBodyFromLidar();
  las.production_lidar_time_offset_s = manifest.production_lidar_time_offset_s;
  las.model = manifest.lidar.model;
  las.min_range_m = options.min_range_m;
  las.max_range_m = options.max_range_m;
  return std::make_unique<LasLidarReader>(las, trajectory);
}

Flight LoadFlight(const std::string& manifest_path, const LoadFlightOptions& options,
                  ProgressSink* progress) {
  const auto start = std::chrono::steady_clock::now();
  Flight header = LoadFlightWithoutPoints(manifest_path, options, progress);
  // An inverse-georeferencing reader keeps a reference to the trajectory while the flight
  // takes the original: it reads through a copy.
  const Trajectory reader_trajectory =
      header.manifest.lidar.format == "las" ? header.trajectory : Trajectory();
  std::unique_ptr<LidarReader> reader =
      OpenFlightLidarReader(header.manifest, reader_trajectory, options);
  Flight flight = LoadFlightFromReader(header.manifest, std::move(header.trajectory), *reader,
                                       options, progress);
  flight.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return flight;
}

FlightLoadStats StreamFlightPoints(const FlightManifest& manifest, const Trajectory& trajectory,
                                   const LoadFlightOptions& options, const FlightPointSink& sink,
                                   ProgressSink* progress) {
  options.Check();
  std::unique_ptr<LidarReader> reader = OpenFlightLidarReader(manifest, trajectory, options);
  return StreamFlightPointsFromReader(manifest, trajectory, *reader, options, sink, progress);
}

}  // namespace boresight

// LoadFlight from a manifest path: kept apart from flight.cc so that code loading from its
// own LidarReader does not link the file readers.
#include <chrono>
#include <utility>

#include "core/flight/flight.h"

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

Flight LoadFlight(const std::string& manifest_path, const LoadFlightOptions& options,
                  ProgressSink* progress) {
  const auto start = std::chrono::steady_clock::now();
  Flight header = LoadFlightWithoutPoints(manifest_path, options, progress);
  std::unique_ptr<LidarReader> reader =
      OpenLidarReader(header.manifest.lidar.path, LidarReaderOptionsFor(header.manifest, options));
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
  std::unique_ptr<LidarReader> reader =
      OpenLidarReader(manifest.lidar.path, LidarReaderOptionsFor(manifest, options));
  return StreamFlightPointsFromReader(manifest, trajectory, *reader, options, sink, progress);
}

}  // namespace boresight

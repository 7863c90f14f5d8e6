// LoadFlight from a manifest path: kept apart from flight.cc so that code loading from its
// own LidarReader does not link the file readers.
#include <chrono>
#include <utility>

#include "core/flight/flight.h"

namespace boresight {

Flight LoadFlight(const std::string& manifest_path, const LoadFlightOptions& options,
                  ProgressSink* progress) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const FlightManifest manifest = LoadFlightManifest(manifest_path);
  if (progress != nullptr) progress->Update("reading trajectory", 0.0);
  if (progress != nullptr && progress->IsCancelRequested()) throw Cancelled{};
  Trajectory trajectory = LoadTrajectory(manifest.trajectory, TrajectoryOptionsFor(options));
  if (progress != nullptr && progress->IsCancelRequested()) throw Cancelled{};
  std::unique_ptr<LidarReader> reader =
      OpenLidarReader(manifest.lidar.path, LidarReaderOptionsFor(manifest, options));
  Flight flight = LoadFlightFromReader(manifest, std::move(trajectory), *reader, options, progress);
  flight.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return flight;
}

}  // namespace boresight

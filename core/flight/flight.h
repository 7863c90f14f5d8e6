#pragma once
// Loading one flight: its manifest, its trajectory and its LiDAR points with their times on
// the trajectory's time base.
//
// LiDAR points are streamed from the reader (OpenLidarReader, core/lidar/lidar_reader.h);
// only the 24-byte LidarPoint of each kept point is held. For each point:
//   time_on_trajectory = lidar time + manifest.lidar_time_offset_s
// and points outside the trajectory's span or inside its gaps are dropped (and counted).
// Decimation keeps every n-th in-span point; a point budget thins uniformly over the whole
// flight by doubling the decimation whenever the kept points would exceed it (so the kept set
// stays spread over the flight, between budget/2 and budget points).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/flight/flight_manifest.h"
#include "core/flight/gps_fix_check.h"
#include "core/lidar/lidar_point.h"
#include "core/lidar/lidar_reader.h"
#include "core/nav/trajectory.h"
#include "core/util/progress.h"

namespace boresight {

struct LoadFlightOptions {
  std::uint64_t decimation = 1;      // keep every n-th in-span point (1 = all)
  std::uint64_t max_points = 0;      // point budget, points; 0 = no limit
  double min_range_m = 0.5;          // closer returns are dropped by the reader, m
  double max_range_m = 200.0;        // farther returns are dropped by the reader, m
  bool keep_second_returns = false;  // dual-return captures: also keep the other return
  TrajectoryOrigin origin = TrajectoryOrigin::kCentre;  // local frame origin
  double max_trajectory_gap_s = 0.5;  // longer record intervals are gaps: their points dropped, s
  void Check() const;                 // throws Error explaining a bad option
};

struct FlightLoadStats {
  std::uint64_t points_read = 0;                // returned by the reader
  std::uint64_t points_before_trajectory = 0;   // dropped: earlier than the trajectory's start
  std::uint64_t points_after_trajectory = 0;    // dropped: later than its end
  std::uint64_t points_in_trajectory_gaps = 0;  // dropped: inside a gap of the trajectory
  std::uint64_t points_decimated = 0;           // dropped by decimation and the point budget
  std::uint64_t points_kept = 0;
  std::uint64_t final_decimation = 1;  // effective: requested x budget doublings
  bool budget_applied = false;
  bool had_to_sort = false;               // the reader's batches were not in time order
  double lidar_time_offset_s = 0.0;       // applied, s
  double first_point_time_gps_sow = 0.0;  // of all points read, after the offset
  double last_point_time_gps_sow = 0.0;
  double trajectory_start_gps_sow = 0.0;
  double trajectory_end_gps_sow = 0.0;
  std::size_t trajectory_records = 0;
  double seconds = 0.0;        // wall time of the load, s
  LidarReadStats lidar;        // the reader's own statistics
  GpsFixComparison gps_fixes;  // lidar.gps_fixes against the trajectory

  std::string BriefReport() const;
};

struct Flight {
  FlightManifest manifest;
  Trajectory trajectory;
  LidarPoints points;  // time-sorted, times on the trajectory's time base
  FlightLoadStats stats;
};

// Reads the manifest's trajectory (TrajectoryFormats(); pose files in the local ENU frame at
// their manifest origin, which becomes the trajectory's frame). Throws Error.
Trajectory LoadTrajectory(const TrajectorySource& source, const TrajectoryOptions& options = {});
// The trajectory options the load options imply.
TrajectoryOptions TrajectoryOptionsFor(const LoadFlightOptions& options);

// The reader options a manifest + load options imply.
LidarReaderOptions LidarReaderOptionsFor(const FlightManifest& manifest,
                                         const LoadFlightOptions& options);

// The reader of the manifest's LiDAR source: OpenLidarReader for a pcap; for format las the
// inverse-georeferencing LasLidarReader (core/flight/las_lidar_reader.h), which needs the
// trajectory. Throws Error.
std::unique_ptr<LidarReader> OpenFlightLidarReader(const FlightManifest& manifest,
                                                   const Trajectory& trajectory,
                                                   const LoadFlightOptions& options);

// Loads the flight a manifest describes: trajectory, then LiDAR through OpenFlightLidarReader.
// Progress goes to `progress` (stages "reading trajectory", "reading <lidar file>"); if it
// requests cancellation the load throws Cancelled. Throws Error for bad files and when no
// point falls inside the trajectory's span (the message gives both time spans).
Flight LoadFlight(const std::string& manifest_path, const LoadFlightOptions& options,
                  ProgressSink* progress = nullptr);

// Same with a given manifest, trajectory and reader (tests, the simulator, other sources).
Flight LoadFlightFromReader(const FlightManifest& manifest, Trajectory trajectory,
                            LidarReader& reader, const LoadFlightOptions& options,
                            ProgressSink* progress = nullptr);

// --- streaming: the flight's points without holding them ----------------------------------
// The same reading and filtering as LoadFlight (time offset, trajectory span and gaps,
// decimation, the same errors for bad files and for no point inside the trajectory), but
// every batch of accepted points goes to the sink and is then discarded, so memory does not
// grow with the recording. Batches arrive in reader order (usually time order; stats.had_to_sort
// tells when they were not), times on the trajectory's time base. The point budget
// (options.max_points) needs the whole flight and must be 0 here (Error otherwise).
using FlightPointSink = std::function<void(const LidarPoints& accepted)>;

// LoadFlight without the LiDAR points: manifest and trajectory (points empty, stats zero).
// Progress and cancellation as LoadFlight's "reading trajectory" stage. Throws Error.
Flight LoadFlightWithoutPoints(const std::string& manifest_path, const LoadFlightOptions& options,
                               ProgressSink* progress = nullptr);

// Opens the manifest's LiDAR recording and streams it through `sink` (stage "reading <file>";
// Cancelled when `progress` asks). Returns the load statistics (points_kept = points given to
// the sink).
FlightLoadStats StreamFlightPoints(const FlightManifest& manifest, const Trajectory& trajectory,
                                   const LoadFlightOptions& options, const FlightPointSink& sink,
                                   ProgressSink* progress = nullptr);

// The same with the sink on a worker thread while the reader decodes on the calling thread
// (at most four batches in between, each copied once): the two stages overlap on two cores.
// Batches reach the sink in the same order; an exception of the sink (Error, Cancelled) ends
// the read and is rethrown here, as is the reader's.
FlightLoadStats StreamFlightPointsOnWorker(const FlightManifest& manifest,
                                           const Trajectory& trajectory,
                                           const LoadFlightOptions& options,
                                           const FlightPointSink& sink,
                                           ProgressSink* progress = nullptr);

// Same with a given reader.
FlightLoadStats StreamFlightPointsFromReader(const FlightManifest& manifest,
                                             const Trajectory& trajectory, LidarReader& reader,
                                             const LoadFlightOptions& options,
                                             const FlightPointSink& sink,
                                             ProgressSink* progress = nullptr);

}  // namespace boresight

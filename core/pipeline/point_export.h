#pragma once
// Deliverables: a flight's points georeferenced with calibrated extrinsics, one file per
// flight line (`boresight export`). The same georeferencing equation as the engine
// (core/segmentation/line_cloud.h):
//   p_local = local_from_body(t + lidar_time_offset_s) * body_from_lidar * p_lidar
// then local -> the output CRS (core/geometry/crs.h; CachedSmoothMap, within 1e-6 m of the
// exact GeographicLib conversion). Points outside the flight lines (turns, climbs) are
// written only with include_turns: into turn_NN, the points between line NN-1 and line NN
// (turn_00 before the first line, turn_<n> after the last; point source id 1000 + NN). The flight
// is streamed (StreamFlightPoints): memory does not grow with it (the reader thread hands batches
// to one georeferencing / writing thread, at most four batches in between); a line's file is
// completed and renamed into place (AtomicFileStream) once the stream has passed its end, so an
// interrupted export leaves only complete files.
//
// Formats (one file per line, named line_NN.<ext>, turns turn_NN.<ext>):
//   las  LAS 1.4 point format 6 (core/flight/las_writer.h): GPS time (trajectory time base,
//        seconds of week), scan angle = the across-track angle atan2(y_body, z_body), intensity
//        x 256, point source id = line id, WKT of the CRS; 1 mm scale (1e-9 deg geographic)
//   pcd  PCL binary PCD v0.7, fields x y z (double, CRS), intensity (uint16), gps_time
//        (double), scan_angle (float, deg), line (uint16)
//   ply  binary little-endian PLY with the same properties, the CRS in a comment

#include <cstdint>
#include <string>
#include <vector>

#include "core/flight/flight.h"
#include "core/geometry/crs.h"
#include "core/segmentation/flight_lines.h"
#include "core/util/progress.h"

namespace boresight {

struct ExportOptions {
  std::string out_dir;         // created if missing
  std::string format = "las";  // las | pcd | ply
  int epsg = 0;                // output CRS; 0 = the WGS 84 UTM zone of the trajectory's centre
  bool include_turns = false;  // also write the points between the lines (turn_NN files)
  LoadFlightOptions load;      // decimation and range filter
  SegmentationOptions segmentation;
  void Check() const;  // throws Error explaining a bad option
};

struct ExportedFile {
  int line_id = 0;  // kTurnIdBase + NN for turn_NN (core/segmentation/flight_lines.h)
  std::string path;
  std::uint64_t points = 0;
};

struct ExportResult {
  Crs crs;
  std::vector<ExportedFile> files;
  std::uint64_t points_written = 0;
  std::uint64_t points_outside_lines = 0;  // turns, climbs: not written
  std::uint64_t points_late = 0;           // came after their line's file was completed
  FlightLoadStats load;
  double seconds = 0.0;
  std::string BriefReport() const;
};

// Exports the flight of `manifest_path` with `body_from_lidar` and the LiDAR time offset
// (LiDAR time + offset = trajectory time). Throws Error (bad inputs, a full disk) and
// Cancelled when `progress` asks; files of lines not yet completed are then not written.
ExportResult ExportFlight(const std::string& manifest_path, const Extrinsics& body_from_lidar,
                          double lidar_time_offset_s, const ExportOptions& options,
                          ProgressSink* progress = nullptr);

// The flight's LAS strips as processing software delivers them (the simulator's LAS flights,
// `boresight simulate --las`): ExportFlight with the manifest's initial extrinsics and time
// offset, in the flight's UTM zone, into `out_dir`, plus a manifest `las_manifest_path`
// (lidar.format: las) naming the strips with those extrinsics as production_body_from_lidar,
// the same trajectory and the same initial values. The strips' GPS times are on the
// trajectory's base, so the new manifest's time offsets are 0. The turns are written too
// (include_turns): the engine uses their points. Returns the export. Throws
// Error.
ExportResult WriteLasFlight(const std::string& manifest_path, const std::string& out_dir,
                            const std::string& las_manifest_path, ProgressSink* progress = nullptr);

}  // namespace boresight

#pragma once
// LiDAR sweeps as PCD files (core/lidar/pcd.h), the manifest's lidar.format "pcd-sweeps":
// a folder of *.pcd files, one sweep each in the sensor frame, read in file-name order (names
// of equal length that hold the sweep's time sort in time order, as bag_to_pcd's do), or a
// single .pcd file.
//
// Fields: x, y, z (floats, m, required); intensity or reflectivity (optional, clamped to
// 0..255); ring or laser_id (optional); a per-point time field (required; found by name and
// type, core/lidar/point_fields.h). Absolute times are in options.time_system ("unix": UTC
// seconds + leap seconds; "gps-sow"); relative times are added to the sweep's stamp, which
// is then the file name's number of seconds ("1635236489.468000000.pcd"). Points that are not
// finite (organised clouds' holes) or outside the range limits are dropped; each sweep's
// points are returned in time order.

#include <memory>
#include <string>

#include "core/lidar/lidar_point.h"
#include "core/lidar/lidar_reader.h"
#include "core/lidar/pcd.h"

namespace boresight {

// Throws Error for a missing folder, a folder without .pcd files or bad options.
std::unique_ptr<LidarReader> OpenPcdSweepsReader(const std::string& path,
                                                 const LidarReaderOptions& options);

// Writes one sweep as the PJLab / Hesai layout: x y z intensity (float32), ring (uint16),
// timestamp (float64, Unix seconds when time_system is kUnix, else GPS seconds of week).
// Throws Error.
void WritePcdSweep(const std::string& path, const LidarPoints& points, PcdData data,
                   TimeSystem time_system, int leap_seconds, int gps_week);

}  // namespace boresight

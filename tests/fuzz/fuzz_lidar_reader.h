#pragma once
// The LiDAR fuzz targets' common body: open a recording with the reader the options name and
// read it to the end, with its report and fraction read; an Error is the reader's answer.

#include <memory>
#include <string>

#include "core/lidar/lidar_reader.h"
#include "core/util/error.h"

namespace boresight::fuzz {

// Reader options of `format` that keep every range.
inline LidarReaderOptions EveryRange(const std::string& format) {
  LidarReaderOptions options;
  options.format = format;
  options.min_range_m = 0.0;
  options.max_range_m = 1e9;
  return options;
}

inline void ReadEveryPoint(const std::string& path, const LidarReaderOptions& options) {
  try {
    std::unique_ptr<LidarReader> reader = OpenLidarReader(path, options);
    LidarPoints batch;
    while (reader->ReadBatch(&batch)) {
    }
    (void)reader->stats().BriefReport();
    (void)reader->FractionRead();
  } catch (const Error&) {
  }
}

}  // namespace boresight::fuzz

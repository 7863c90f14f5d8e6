#pragma once
// Plain data handed between the worker thread and the session model. Every value is a copy or
// a shared pointer to immutable data, so it can cross threads in a queued signal.

#include <Eigen/Core>
#include <QMetaType>
#include <QString>
#include <memory>
#include <string>
#include <vector>

#include "core/pipeline/pipeline.h"

namespace boresight {
struct Flight;
}

namespace boresight::ui {

// The trajectory, thinned for display and charts.
struct TrajectorySamples {
  std::vector<double> time_s;                     // since the first record, s
  std::vector<double> heading_deg;                // true heading, (-180, 180]
  std::vector<double> height_m;                   // ellipsoidal, m
  std::vector<Eigen::Vector3d> position_local_m;  // local ENU, m
  double start_time_gps_sow = 0.0;
};

// A flight loaded and cut into posed line clouds, ready for tuning.
struct LoadedFlight {
  std::shared_ptr<const Flight> flight;
  QString manifest_path;
  std::string name;
  Extrinsics manifest_extrinsics;  // the initial guess written in the manifest
  SegmentationResult segmentation;
  std::shared_ptr<const std::vector<LineCloud>> clouds;
  TrajectorySamples trajectory;
  std::vector<InputFile> inputs;  // the flight's files with their checksums
  std::size_t raw_points = 0;     // LiDAR points in the flight
  double seconds = 0.0;           // wall time of the load, s
};

// Planes detected with some extrinsics and associated across lines.
struct PlaneSet {
  Extrinsics extrinsics;  // the extrinsics the lines were georeferenced with
  std::vector<PlaneDetectionResult> detections;
  std::vector<DetectedPlane> planes;  // AllPlanes(detections)
  AssociationResult association;
  std::string note;  // set when the manual associations could not be applied
  double seconds = 0.0;
};

}  // namespace boresight::ui

Q_DECLARE_METATYPE(std::shared_ptr<const boresight::ui::LoadedFlight>)
Q_DECLARE_METATYPE(std::shared_ptr<const boresight::ui::PlaneSet>)
Q_DECLARE_METATYPE(boresight::SolverIteration)
Q_DECLARE_METATYPE(boresight::OuterIteration)
Q_DECLARE_METATYPE(std::shared_ptr<const boresight::CalibrationResult>)

#pragma once
// Plain data handed between the worker thread and the session model. Every value is a copy or
// a shared pointer to immutable data, so it can cross threads in a queued signal.

#include <Eigen/Core>
#include <QMetaType>
#include <QString>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/pipeline/pipeline.h"

namespace boresight::ui {

// The trajectory, thinned for display and charts.
struct TrajectorySamples {
  std::vector<double> time_s;                     // since the first record, s
  std::vector<double> heading_deg;                // true heading, (-180, 180]
  std::vector<double> height_m;                   // ellipsoidal, m
  std::vector<Eigen::Vector3d> position_local_m;  // local ENU, m
  double start_time_gps_sow = 0.0;
};

// A flight loaded and cut into posed line clouds, ready for tuning: the core's PreparedFlight,
// the same clouds `boresight calibrate` builds from the whole recording, and what the views
// show of it.
struct LoadedFlight {
  std::shared_ptr<const PreparedFlight> prepared;
  QString manifest_path;
  std::string name;
  Extrinsics manifest_extrinsics;  // the initial guess written in the manifest
  SegmentationResult segmentation;
  std::shared_ptr<const std::vector<LineCloud>> clouds;  // prepared->clouds
  TrajectorySamples trajectory;
  std::vector<InputFile> inputs;     // the flight's files with their checksums (FlightInputs)
  std::vector<StageTiming> timings;  // segmentation and line clouds, s
  std::size_t raw_points = 0;        // LiDAR points read inside the trajectory's span
  double seconds = 0.0;              // wall time of the load, s
};

// Planes detected with some extrinsics and associated across lines, as the calibration's
// first round finds them (DetectRoundPlanes): per (line, beam group) unless manual decisions
// exist, with the first round's scaled thresholds.
struct PlaneSet {
  Extrinsics extrinsics;  // the extrinsics the lines were georeferenced with
  // Per beam group (planes' line_id is then a sub-cloud id) or per whole line. Either way the
  // planes' point_indices index the whole flight line's cloud.
  bool beam_split = false;
  int beam_groups = 1;
  std::vector<int> flight_line_of;  // per sub-cloud id: its flight line (beam_split only)
  std::vector<int> beam_group_of;   // per sub-cloud id: its beam group (beam_split only)
  // Per plane line_id: the flight line the association counts (empty: line ids are counted),
  // as RoundPlanes::association_flight_line_of.
  std::vector<int> association_flight_line_of;
  PlaneDetectionOptions detection;         // as used (first-round scaled thresholds)
  AssociationOptions association_options;  // as used
  std::vector<PlaneDetectionResult> detections;
  std::vector<DetectedPlane> planes;  // AllPlanes(detections)
  AssociationResult association;
  std::string note;  // set when the manual associations could not be applied
  double seconds = 0.0;

  // The flight line a plane's line_id belongs to.
  int FlightLineOf(int cloud_id) const {
    return beam_split ? flight_line_of.at(static_cast<std::size_t>(cloud_id)) : cloud_id;
  }
};

// Every solver iteration of a run in order, with its outer round (CalibrationResult keeps the
// last round's only); the convergence chart is drawn from it.
struct SolverTraceEntry {
  int outer_iteration = 0;
  SolverIteration iteration;
};
using SolverTrace = std::vector<SolverTraceEntry>;

}  // namespace boresight::ui

Q_DECLARE_METATYPE(std::shared_ptr<const boresight::ui::LoadedFlight>)
Q_DECLARE_METATYPE(std::shared_ptr<const boresight::ui::PlaneSet>)
Q_DECLARE_METATYPE(boresight::SolverIteration)
Q_DECLARE_METATYPE(boresight::OuterIteration)
Q_DECLARE_METATYPE(std::shared_ptr<const boresight::CalibrationResult>)
Q_DECLARE_METATYPE(std::shared_ptr<const boresight::ui::SolverTrace>)

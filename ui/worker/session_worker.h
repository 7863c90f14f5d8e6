#pragma once
// The worker that runs the core's long stages off the GUI thread. It lives on its own QThread
// (owned by FlightSessionModel); requests arrive as queued slot calls carrying copies of the
// options, results leave as queued signals carrying copies or shared immutable data. One
// request runs at a time. Cancel(job) may be called from any thread: it stops that job's
// request, and every earlier job's, at the core's next cancellation check (well under a
// second), and one still waiting in the queue is answered `cancelled` without running.

#include <QObject>
#include <QString>
#include <atomic>
#include <memory>

#include "core/flight/flight.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/point_export.h"
#include "core/sim/simulator.h"
#include "ui/model/session_types.h"
#include "ui/model/strip_qa_types.h"

namespace boresight::ui {

// Every request carries the model's job number; every signal answers with it, so results of
// a job the user already cancelled are recognised and dropped.
struct LoadRequest {
  int job = 0;
  QString manifest_path;
  bool simulate_if_missing = false;  // the demo: simulate into the manifest's folder first
  SimulationOptions simulation;      // used when simulating
  LoadFlightOptions load;            // decimation and ranges of the reader (no point budget)
  PipelineOptions options;           // segmentation, line cloud and sampling options are used
};

struct DetectRequest {
  int job = 0;
  std::shared_ptr<const std::vector<LineCloud>> clouds;
  Extrinsics extrinsics;
  PipelineOptions options;
  ManualAssociations manual;
  bool whole_lines = false;  // detect per whole line even without manual decisions
};

// CalibratePreparedFlight on the loaded flight: the CLI's calibration of the same manifest.
struct CalibrateRequest {
  int job = 0;
  std::shared_ptr<const PreparedFlight> flight;
  Extrinsics initial;
  PipelineOptions options;
  ManualAssociations manual;
};

// ExportFlight (core/pipeline/point_export.h): the flight's points georeferenced with given
// extrinsics, one file per line, as `boresight export` writes them.
struct ExportPointsRequest {
  int job = 0;
  QString manifest_path;
  Extrinsics body_from_lidar;
  double lidar_time_offset_s = 0.0;  // LiDAR time + this = trajectory time, s
  ExportOptions options;
};

class SessionWorker : public QObject {
  Q_OBJECT

 public:
  SessionWorker();
  // Thread-safe: cancels the requests of job numbers up to `job` (the model's numbers only
  // grow; a later job's request is not affected, whenever it runs).
  void Cancel(int job);
  // Thread-safe: strip QA requests with an id below `id` stop at their next cancellation
  // check (a newer one supersedes them); the jobs above are not affected.
  void SupersedeStripQa(int id) { latest_strip_qa_.store(id); }

 public slots:
  void Load(const boresight::ui::LoadRequest& request);
  void Detect(const boresight::ui::DetectRequest& request);
  void Calibrate(const boresight::ui::CalibrateRequest& request);
  void ExportPoints(const boresight::ui::ExportPointsRequest& request);
  // The strip-difference maps and profiles (core/qa), before and after calibration.
  void ComputeStripQa(const boresight::ui::StripQaRequest& request);

 signals:
  void progress(int job, const QString& stage, double fraction);
  void loaded(int job, std::shared_ptr<const boresight::ui::LoadedFlight> flight);
  void detected(int job, std::shared_ptr<const boresight::ui::PlaneSet> planes);
  void solverIteration(int job, int outer_iteration, const boresight::SolverIteration& iteration);
  void outerIteration(int job, const boresight::OuterIteration& iteration);
  // `trace`: every solver iteration of every round.
  void calibrated(int job, std::shared_ptr<const boresight::CalibrationResult> result,
                  std::shared_ptr<const boresight::ui::SolverTrace> trace);
  // `report`: ExportResult::BriefReport (the files and their points).
  void pointsExported(int job, const QString& report);
  void cancelled(int job, const QString& what);
  void stripQaComputed(std::shared_ptr<const boresight::ui::StripQaResult> result);
  void stripQaFailed(int id, const QString& message);
  // `what` names the job; `message` says what went wrong and what to do.
  void failed(int job, const QString& what, const QString& message);

 private:
  std::atomic<int> cancelled_through_{0};  // the highest job number cancelled
  std::atomic<int> latest_strip_qa_{0};
};

}  // namespace boresight::ui

Q_DECLARE_METATYPE(boresight::ui::LoadRequest)
Q_DECLARE_METATYPE(boresight::ui::DetectRequest)
Q_DECLARE_METATYPE(boresight::ui::CalibrateRequest)
Q_DECLARE_METATYPE(boresight::ui::ExportPointsRequest)

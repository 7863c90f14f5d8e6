#pragma once
// The state of one calibration session, shared by every widget: the loaded flight and its
// line clouds, the options and initial extrinsics being tuned, the detected and associated
// planes with the user's manual decisions, the selection, and the last calibration. Long work
// goes to a SessionWorker on a QThread owned here; everything else runs on the GUI thread and
// is fast (display re-georeferencing of a decimated subset, manual re-association).
//
// Widgets call the setters and listen to the signals; they never talk to the worker.

#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/flight/flight.h"
#include "core/pipeline/manual_decisions.h"
#include "core/pipeline/pipeline.h"
#include "core/sim/simulator.h"
#include "ui/charts/heading_chart.h"
#include "ui/model/session_types.h"
#include "ui/view3d/cloud_view.h"

class QThread;
class QTimer;

namespace boresight::ui {

class SessionWorker;
class StripQaModel;
struct SessionFile;

class FlightSessionModel : public QObject {
  Q_OBJECT

 public:
  enum class Job { kNone, kLoading, kDetecting, kCalibrating, kExporting };

  explicit FlightSessionModel(QObject* parent = nullptr);
  ~FlightSessionModel() override;  // cancels the running job and joins the worker thread

  // --- opening ---------------------------------------------------------------------------
  // Loads a flight manifest in the background (progress, cancellable).
  void OpenFlight(const QString& manifest_path);
  // The built-in demo: simulated into the cache folder on first use, then loaded.
  void OpenDemo();
  QString DemoManifestPath() const;
  // The simulation used for the demo (tests use a smaller one). Default: scenario "demo".
  void SetDemoSimulation(const SimulationOptions& options, const QString& folder_name);
  const SimulationOptions& demo_simulation() const { return demo_simulation_; }
  // How flights are read (point budget). Default: at most 4 million points.
  void SetLoadOptions(const LoadFlightOptions& options) { load_options_ = options; }

  // --- jobs --------------------------------------------------------------------------------
  Job job() const { return job_; }
  bool busy() const { return job_ != Job::kNone; }
  // Stops the running job: the model is idle at once and drops the job's result; the worker
  // stops at the core's next cancellation check.
  void Cancel();
  // Time from the last Cancel() until the worker had really stopped, ms (-1: not yet known).
  double last_worker_stop_ms() const { return last_worker_stop_ms_; }

  // --- state -------------------------------------------------------------------------------
  bool has_flight() const { return flight_ != nullptr; }
  const LoadedFlight* flight() const { return flight_.get(); }
  QString manifest_path() const;
  const PipelineOptions& options() const { return options_; }
  // Detection and association options; schedules a re-detection after a pause if enabled.
  void SetOptions(const PipelineOptions& options);
  const Extrinsics& extrinsics() const { return extrinsics_; }
  // Moves the displayed cloud to these initial extrinsics at once (decimated subset).
  void SetExtrinsics(const Extrinsics& extrinsics);
  void ResetExtrinsics();
  const Extrinsics& reference_extrinsics() const;
  void SetAutoDetect(bool enabled) { auto_detect_ = enabled; }
  int auto_detect_delay_ms() const { return 1000; }

  const PlaneSet* planes() const { return planes_.get(); }
  // The association in effect: the detected planes with the manual decisions applied.
  const AssociationResult& association() const { return association_; }
  const ManualAssociations& manual() const { return manual_; }
  const CalibrationResult* result() const { return result_.get(); }
  std::shared_ptr<const CalibrationResult> shared_result() const { return result_; }
  // Every solver iteration of the run that gave result() (null when unknown).
  const SolverTrace* solver_trace() const { return trace_.get(); }
  // The result came from a version 1 session file: a summary, nothing to export from.
  bool result_is_summary() const { return result_is_summary_; }

  // --- display -----------------------------------------------------------------------------
  void SetMaxDisplayPoints(std::size_t max_points);
  std::size_t max_display_points() const { return max_display_points_; }
  const DisplayCloud& display_cloud() const { return display_; }
  // Where display positions are relative to: display point + origin = local ENU, m.
  const Eigen::Vector3d& display_origin() const { return display_origin_m_; }
  DisplayTrajectory display_trajectory() const;
  HeadingChartData heading_chart_data() const;
  double last_georeference_ms() const { return last_georeference_ms_; }
  // Re-georeferences the display subset with `extrinsics` (does not change the session).
  std::vector<Eigen::Vector3f> DisplayPositions(const Extrinsics& extrinsics) const;

  // --- the slider's preview ------------------------------------------------------------------
  // An interactive edit (the tuning panel): as SetExtrinsics, but when the whole display took
  // longer than preview_budget_ms() to move (its last georeferencing + draw, SetLastDrawMs),
  // only every preview_stride()-th display point is moved at once (displayPreviewMoved), and
  // the whole display once the extrinsics have rested for kPreviewSettleMs (displayMoved).
  void EditExtrinsics(const Extrinsics& extrinsics);
  static constexpr double kPreviewBudgetMs = 80.0;
  static constexpr int kPreviewSettleMs = 150;
  // kPreviewBudgetMs unless set (> 0).
  void SetPreviewBudgetMs(double budget_ms);
  double preview_budget_ms() const { return preview_budget_ms_; }
  // The view's time to draw the whole display cloud, ms (sets the preview's stride).
  void SetLastDrawMs(double draw_ms);
  // 1 = no preview (the whole display fits the budget).
  std::size_t preview_stride() const;
  const std::vector<Eigen::Vector3f>& preview_positions() const { return preview_positions_; }
  // The display index of each preview position.
  const std::vector<std::uint32_t>& preview_display_index() const { return preview_index_; }
  double last_preview_georeference_ms() const { return last_preview_georeference_ms_; }
  bool preview_pending() const;  // a preview is shown, the whole display not yet moved

  // --- selection and planes ------------------------------------------------------------------
  int selected_line() const { return selected_line_; }
  void SelectLine(int line_id);  // -1 clears
  int selected_plane() const { return selected_plane_; }
  // Index into planes()->planes, -1 clears. `add` (ctrl-click) toggles the plane in the
  // picked set instead of replacing it.
  void SelectPlane(int plane, bool add = false);
  const std::vector<int>& picked_planes() const { return picked_planes_; }
  int LineOfDisplayPoint(int index) const;
  int PlaneOfDisplayPoint(int index) const;
  int GroupOfPlane(int plane) const;  // -1 when in no group
  PlaneRef RefOfPlane(int plane) const;
  int PlaneOfRef(const PlaneRef& ref) const;  // -1 when absent

  // Detects and associates planes as the calibration's first round does (DetectRoundPlanes):
  // per (line, beam group) without manual decisions, per whole line with them.
  void RequestDetection();
  // Manual decisions (applied at once to the association, saved with the session). They name
  // planes of whole lines: on planes detected per beam group, the first decision re-detects
  // per whole line and is then applied to the whole-line planes that cover the picked ones
  // (MatchPlane); a picked plane no whole-line plane covers is named in a notice.
  void AddPlaneToGroup(int plane, int group);  // group -1: start a new manual group
  void GroupPlanes(const std::vector<int>& planes);
  void SplitGroup(int group);
  void ExcludePlane(int plane);
  void ClearManualAssociations();
  // Decisions waiting for the planes of whole lines (0 once they are applied).
  int pending_decision_count() const { return static_cast<int>(pending_decisions_.size()); }

  // --- calibration -----------------------------------------------------------------------------
  // Starts a run; with decisions still waiting for whole-line planes, once they are applied.
  void RunCalibration();
  // The manual decisions the last started run was given.
  const ManualAssociations& last_run_manual() const { return last_run_manual_; }

  // The strip-difference maps and the profile (worker thread); owned here.
  StripQaModel* strip_qa() const { return strip_qa_; }

  // --- files --------------------------------------------------------------------------------
  // Throws Error with a message for the user.
  void SaveSession(const QString& path);
  // Manual decisions taken since the flight or its session was opened or last saved
  // (pending ones on beam-group planes included).
  bool has_unsaved_decisions() const {
    return manual_ != saved_manual_ || !pending_decisions_.empty();
  }
  // Opens the session's flight and applies its options, extrinsics, manual associations and
  // last result once it has loaded.
  void OpenSession(const QString& path);
  // The calibration file, with the core's writer (same schema as the CLI).
  void ExportCalibration(const QString& path) const;
  // The flight's points georeferenced, one file per line, into `dir` (format las, pcd or ply),
  // in the background as `boresight export` writes them: with the calibrated extrinsics and
  // time offset when a usable result is in effect, else with the current extrinsics and the
  // manifest's offset. Ends with pointsExported, or errorOccurred / jobCancelled.
  void ExportPoints(const QString& dir, const QString& format);

 signals:
  void jobChanged(boresight::ui::FlightSessionModel::Job job);
  void progress(const QString& stage, double fraction);
  void flightLoaded();
  void displayChanged(bool reset_camera);  // the cloud's attributes or point set changed
  void displayMoved();                     // the positions only (extrinsic slider)
  void displayPreviewMoved();              // preview_positions() (EditExtrinsics)
  void planesChanged();
  void optionsChanged();
  void extrinsicsChanged();
  void selectionChanged();
  void calibrationStarted();
  void solverIteration(int outer_iteration, const boresight::SolverIteration& iteration);
  void outerIteration(const boresight::OuterIteration& iteration);
  void calibrationFinished();
  void pointsExported(const QString& report);
  void jobCancelled(const QString& what);
  // A message that says what went wrong and what to do.
  void errorOccurred(const QString& title, const QString& message);
  void notice(const QString& message);
  // What just happened, for the status bar (no box).
  void statusMessage(const QString& message);

 private:
  // Makes `job` the current job and returns its number (requests carry it).
  int StartJob(Job job);
  void FinishJob();
  bool IsCurrent(int job) const { return job == job_id_ && job_ != Job::kNone; }
  void OnLoaded(int job, std::shared_ptr<const LoadedFlight> flight);
  void OnDetected(int job, std::shared_ptr<const PlaneSet> planes);
  void OnPointsExported(int job, const QString& report);
  void OnCalibrated(int job, std::shared_ptr<const CalibrationResult> result,
                    std::shared_ptr<const SolverTrace> trace);
  // True when the planes are per whole line; else keeps `decision` for them and starts a
  // whole-line detection.
  bool EnsureWholeLinePlanes(PendingDecision decision);
  PlaneFootprint FootprintOf(int plane) const;
  std::vector<PlaneFootprint> FootprintsOfGroup(int group) const;
  // The whole-line plane that covers `footprint` (index into planes_->planes), -1 if none.
  int MatchFootprint(const PlaneFootprint& footprint) const;
  // Applies pending_decisions_ to the (whole-line) planes just detected.
  void ApplyPendingDecisions();
  void SplitPlanes(const std::vector<PlaneRef>& members);
  void OnFailed(int job, const QString& what, const QString& message);
  void OnCancelled(int job, const QString& what);
  void OnWorkerStopped(int job);
  void RebuildDisplay(bool reset_camera);
  // The whole display to extrinsics_ (displayMoved); ends a preview.
  void MoveDisplay();
  // Every `stride`-th display point of each line georeferenced with `extrinsics` (1: the whole
  // display), the lines side by side; `*milliseconds`: the time it took.
  std::vector<Eigen::Vector3f> GeoreferenceDisplay(const Extrinsics& extrinsics, std::size_t stride,
                                                   double* milliseconds) const;
  void RefreshPlaneAttributes();
  void Reassociate();
  void ScheduleDetection();

  QThread* thread_ = nullptr;
  SessionWorker* worker_ = nullptr;
  StripQaModel* strip_qa_ = nullptr;
  QTimer* detect_timer_ = nullptr;
  Job job_ = Job::kNone;
  int job_id_ = 0;
  int cancelled_job_id_ = -1;
  QElapsedTimer cancel_timer_;
  double last_worker_stop_ms_ = -1.0;
  bool detection_pending_ = false;
  bool auto_detect_ = true;

  SimulationOptions demo_simulation_;
  LoadFlightOptions load_options_;
  QString demo_folder_ = QStringLiteral("demo-flight");
  std::shared_ptr<const LoadedFlight> flight_;
  PipelineOptions options_;
  Extrinsics extrinsics_;
  std::shared_ptr<const PlaneSet> planes_;
  AssociationResult association_;  // of planes_, with manual_ applied
  ManualAssociations manual_;
  ManualAssociations saved_manual_;  // as last opened or saved in a session
  std::shared_ptr<const CalibrationResult> result_;
  std::shared_ptr<const SolverTrace> trace_;
  bool result_is_summary_ = false;
  bool whole_lines_ = false;  // detect per whole line (the user is picking planes)
  std::vector<PendingDecision> pending_decisions_;  // taken on beam-group planes
  bool run_after_detection_ = false;                // RunCalibration once they are applied
  ManualAssociations last_run_manual_;
  std::unique_ptr<SessionFile> pending_session_;

  std::size_t max_display_points_ = 300000;
  std::vector<std::size_t> display_stride_;      // per line cloud
  std::vector<std::size_t> display_line_begin_;  // first display index of each line cloud
  Eigen::Vector3d display_origin_m_ = Eigen::Vector3d::Zero();
  DisplayCloud display_;
  double last_georeference_ms_ = 0.0;
  double last_draw_ms_ = 0.0;  // of the whole display
  double preview_budget_ms_ = kPreviewBudgetMs;
  std::vector<Eigen::Vector3f> preview_positions_;
  std::vector<std::uint32_t> preview_index_;
  double last_preview_georeference_ms_ = 0.0;
  QTimer* preview_settle_timer_ = nullptr;
  int selected_line_ = -1;
  int selected_plane_ = -1;
  std::vector<int> picked_planes_;
};

}  // namespace boresight::ui

Q_DECLARE_METATYPE(boresight::ui::FlightSessionModel::Job)

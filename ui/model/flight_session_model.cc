#include "ui/model/flight_session_model.h"

#include <QDir>
#include <QFileInfo>
#include <QStandardPaths>
#include <QThread>
#include <QTimer>
#include <algorithm>
#include <limits>
#include <set>

#include "core/pipeline/calibration_io.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"
#include "ui/model/session_file.h"
#include "ui/model/strip_qa_model.h"
#include "ui/worker/session_worker.h"

namespace boresight::ui {

namespace {

void RegisterMetaTypes() {
  qRegisterMetaType<std::shared_ptr<const LoadedFlight>>();
  qRegisterMetaType<std::shared_ptr<const PlaneSet>>();
  qRegisterMetaType<std::shared_ptr<const CalibrationResult>>();
  qRegisterMetaType<std::shared_ptr<const SolverTrace>>();
  qRegisterMetaType<SolverIteration>();
  qRegisterMetaType<OuterIteration>();
  qRegisterMetaType<LoadRequest>();
  qRegisterMetaType<DetectRequest>();
  qRegisterMetaType<CalibrateRequest>();
  qRegisterMetaType<ExportPointsRequest>();
  qRegisterMetaType<FlightSessionModel::Job>();
}

}  // namespace

FlightSessionModel::FlightSessionModel(QObject* parent) : QObject(parent) {
  RegisterMetaTypes();
  demo_simulation_ = ScenarioOptions("demo");
  // The flight is streamed into its line clouds as `boresight calibrate` does (no point
  // budget), so the app calibrates on the same data.
  load_options_.max_points = 0;
  thread_ = new QThread(this);
  thread_->setObjectName(QStringLiteral("boresight-worker"));
  worker_ = new SessionWorker();
  worker_->moveToThread(thread_);
  connect(thread_, &QThread::finished, worker_, &QObject::deleteLater);
  connect(worker_, &SessionWorker::progress, this,
          [this](int job, const QString& stage, double fraction) {
            if (IsCurrent(job)) emit progress(stage, fraction);
          });
  connect(worker_, &SessionWorker::loaded, this, &FlightSessionModel::OnLoaded);
  connect(worker_, &SessionWorker::detected, this, &FlightSessionModel::OnDetected);
  connect(worker_, &SessionWorker::calibrated, this, &FlightSessionModel::OnCalibrated);
  connect(worker_, &SessionWorker::pointsExported, this, &FlightSessionModel::OnPointsExported);
  connect(worker_, &SessionWorker::solverIteration, this,
          [this](int job, int outer, SolverIteration it) {
            if (IsCurrent(job)) emit solverIteration(outer, it);
          });
  connect(worker_, &SessionWorker::outerIteration, this, [this](int job, OuterIteration it) {
    if (IsCurrent(job)) emit outerIteration(it);
  });
  connect(worker_, &SessionWorker::failed, this, &FlightSessionModel::OnFailed);
  connect(worker_, &SessionWorker::cancelled, this, &FlightSessionModel::OnCancelled);
  thread_->start();
  strip_qa_ = new StripQaModel(this, worker_);

  detect_timer_ = new QTimer(this);
  detect_timer_->setSingleShot(true);
  detect_timer_->setInterval(auto_detect_delay_ms());
  connect(detect_timer_, &QTimer::timeout, this, &FlightSessionModel::RequestDetection);
  preview_settle_timer_ = new QTimer(this);
  preview_settle_timer_->setSingleShot(true);
  preview_settle_timer_->setInterval(kPreviewSettleMs);
  connect(preview_settle_timer_, &QTimer::timeout, this, [this] { MoveDisplay(); });
}

FlightSessionModel::~FlightSessionModel() {
  worker_->Cancel(std::numeric_limits<int>::max());
  worker_->SupersedeStripQa(std::numeric_limits<int>::max());
  thread_->quit();
  thread_->wait();
}

// --- opening ---------------------------------------------------------------------------------

QString FlightSessionModel::DemoManifestPath() const {
  // The folder name carries a digest of every simulation knob, so a changed demo (other
  // options, another simulator version) is simulated afresh instead of reusing stale files.
  std::string knobs;
  for (const SimulationKnob& knob : SimulationKnobs(demo_simulation_)) {
    knobs += knob.name + "=" + knob.value + "\n";
  }
  const QString digest = QString::fromStdString(Sha256OfBytes(knobs).substr(0, 12));
  const QString cache = QStandardPaths::writableLocation(QStandardPaths::CacheLocation);
  return QDir(cache).filePath(demo_folder_ + "-" + digest + QStringLiteral("/flight.yaml"));
}

void FlightSessionModel::SetDemoSimulation(const SimulationOptions& options,
                                           const QString& folder_name) {
  demo_simulation_ = options;
  demo_folder_ = folder_name;
}

void FlightSessionModel::OpenFlight(const QString& manifest_path) {
  if (busy()) {
    emit errorOccurred(tr("Busy"), tr("Wait for the running job to finish, or cancel it, "
                                      "before opening another flight."));
    return;
  }
  if (!QFileInfo::exists(manifest_path)) {
    emit errorOccurred(tr("Cannot open flight"),
                       tr("%1 does not exist. Choose a flight manifest (.yaml) with "
                          "File > Open, or try File > Open demo.")
                           .arg(manifest_path));
    return;
  }
  LoadRequest request;
  request.manifest_path = QFileInfo(manifest_path).absoluteFilePath();
  request.options = options_;
  request.load = load_options_;
  request.job = StartJob(Job::kLoading);
  QMetaObject::invokeMethod(worker_, "Load", Qt::QueuedConnection,
                            Q_ARG(boresight::ui::LoadRequest, request));
}

void FlightSessionModel::OpenDemo() {
  if (busy()) {
    emit errorOccurred(tr("Busy"), tr("Wait for the running job to finish, or cancel it."));
    return;
  }
  const QString path = DemoManifestPath();
  QDir().mkpath(QFileInfo(path).absolutePath());
  LoadRequest request;
  request.manifest_path = path;
  request.simulate_if_missing = true;
  request.simulation = demo_simulation_;
  request.options = options_;
  request.load = load_options_;
  request.job = StartJob(Job::kLoading);
  QMetaObject::invokeMethod(worker_, "Load", Qt::QueuedConnection,
                            Q_ARG(boresight::ui::LoadRequest, request));
}

int FlightSessionModel::StartJob(Job job) {
  job_ = job;
  ++job_id_;
  emit jobChanged(job_);
  return job_id_;
}

void FlightSessionModel::FinishJob() {
  job_ = Job::kNone;
  emit jobChanged(job_);
}

void FlightSessionModel::Cancel() {
  if (!busy()) return;
  static const char* kNames[] = {"", "Loading", "Plane detection", "Calibration"};
  const QString what = tr(kNames[static_cast<int>(job_)]);
  worker_->Cancel(job_id_);
  cancelled_job_id_ = job_id_;
  cancel_timer_.start();
  last_worker_stop_ms_ = -1.0;
  detection_pending_ = false;
  run_after_detection_ = false;
  pending_session_.reset();
  FinishJob();
  emit jobCancelled(what);
}

void FlightSessionModel::OnWorkerStopped(int job) {
  if (job == cancelled_job_id_ && last_worker_stop_ms_ < 0) {
    last_worker_stop_ms_ = cancel_timer_.nsecsElapsed() * 1e-6;
  }
}

void FlightSessionModel::OnLoaded(int job, std::shared_ptr<const LoadedFlight> flight) {
  OnWorkerStopped(job);
  if (!IsCurrent(job)) return;
  flight_ = std::move(flight);
  planes_.reset();
  association_ = AssociationResult();
  manual_ = ManualAssociations();
  saved_manual_ = ManualAssociations();
  result_.reset();
  trace_.reset();
  result_is_summary_ = false;
  whole_lines_ = false;
  pending_decisions_.clear();
  run_after_detection_ = false;
  selected_line_ = selected_plane_ = -1;
  picked_planes_.clear();
  extrinsics_ = flight_->manifest_extrinsics;
  std::unique_ptr<SessionFile> session = std::move(pending_session_);
  if (session) {
    options_ = session->options;
    extrinsics_ = session->initial;
    manual_ = session->manual;
    saved_manual_ = manual_;
    result_ = session->result;
    trace_ = session->trace;
    result_is_summary_ = session->result_is_summary;
  }
  FinishJob();
  RebuildDisplay(/*reset_camera=*/true);
  strip_qa_->OnFlightLoaded(session ? session->profile : std::nullopt);
  emit flightLoaded();
  emit optionsChanged();
  emit extrinsicsChanged();
  emit planesChanged();
  emit selectionChanged();
  if (result_) emit calibrationFinished();
  if (result_ && !result_is_summary_) {
    const std::vector<std::string> changed = ChangedInputs(result_->inputs, flight_->inputs);
    if (!changed.empty()) {
      QStringList roles;
      for (const std::string& role : changed) roles << QString::fromStdString(role);
      emit notice(tr("The flight's files changed since the saved calibration was computed (%1 "
                     "differ in size or SHA-256): the result shown is of other data. Run the "
                     "calibration again before exporting it.")
                      .arg(roles.join(", ")));
    }
  }
  if (result_ && result_is_summary_) {
    emit notice(
        tr("This session was saved by an earlier boresight-studio, which kept only a summary "
           "of the last calibration: the results panel shows it, but exporting the "
           "calibration or a report needs a new run (Calibration > Run calibration)."));
  }
  RequestDetection();
}

// --- options and extrinsics ------------------------------------------------------------------

QString FlightSessionModel::manifest_path() const {
  return flight_ ? flight_->manifest_path : QString();
}

const Extrinsics& FlightSessionModel::reference_extrinsics() const {
  static const Extrinsics kZero;
  return flight_ ? flight_->manifest_extrinsics : kZero;
}

void FlightSessionModel::SetOptions(const PipelineOptions& options) {
  options_ = options;
  emit optionsChanged();
  ScheduleDetection();
}

void FlightSessionModel::SetExtrinsics(const Extrinsics& extrinsics) {
  extrinsics_ = extrinsics;
  MoveDisplay();
  emit extrinsicsChanged();
  ScheduleDetection();
}

void FlightSessionModel::ResetExtrinsics() { SetExtrinsics(reference_extrinsics()); }

void FlightSessionModel::ScheduleDetection() {
  if (auto_detect_ && flight_) detect_timer_->start();
}

// --- selection -------------------------------------------------------------------------------

void FlightSessionModel::SelectLine(int line_id) {
  if (selected_line_ == line_id) return;
  selected_line_ = line_id;
  emit selectionChanged();
}

void FlightSessionModel::SelectPlane(int plane, bool add) {
  if (!planes_ || plane >= static_cast<int>(planes_->planes.size())) plane = -1;
  if (plane < 0) {
    picked_planes_.clear();
  } else if (add) {
    const auto it = std::find(picked_planes_.begin(), picked_planes_.end(), plane);
    if (it != picked_planes_.end()) {
      picked_planes_.erase(it);
    } else {
      picked_planes_.push_back(plane);
    }
  } else {
    picked_planes_ = {plane};
  }
  selected_plane_ = plane;
  if (plane >= 0) selected_line_ = planes_->FlightLineOf(planes_->planes[plane].line_id);
  emit selectionChanged();
}

int FlightSessionModel::LineOfDisplayPoint(int index) const {
  if (index < 0 || index >= static_cast<int>(display_.line_id.size())) return -1;
  return display_.line_id[index];
}

int FlightSessionModel::PlaneOfDisplayPoint(int index) const {
  if (index < 0 || index >= static_cast<int>(display_.plane_id.size())) return -1;
  return display_.plane_id[index];
}

int FlightSessionModel::GroupOfPlane(int plane) const {
  if (!planes_ || plane < 0 || plane >= static_cast<int>(planes_->planes.size())) return -1;
  const PlaneRef ref = RefOfPlane(plane);
  for (const PlaneGroup& g : association_.groups) {
    if (std::find(g.members.begin(), g.members.end(), ref) != g.members.end()) return g.id;
  }
  return -1;
}

PlaneRef FlightSessionModel::RefOfPlane(int plane) const {
  const DetectedPlane& p = planes_->planes[plane];
  return PlaneRef{p.line_id, p.plane_index};
}

int FlightSessionModel::PlaneOfRef(const PlaneRef& ref) const {
  if (!planes_) return -1;
  for (std::size_t p = 0; p < planes_->planes.size(); ++p) {
    if (planes_->planes[p].line_id == ref.line_id &&
        planes_->planes[p].plane_index == ref.plane_index) {
      return static_cast<int>(p);
    }
  }
  return -1;
}

// --- planes ----------------------------------------------------------------------------------

void FlightSessionModel::RequestDetection() {
  detect_timer_->stop();
  if (!flight_) return;
  if (busy()) {
    detection_pending_ = true;
    return;
  }
  detection_pending_ = false;
  DetectRequest request;
  request.clouds = flight_->clouds;
  request.extrinsics = extrinsics_;
  request.options = options_;
  request.manual = manual_;
  request.whole_lines = whole_lines_;
  request.job = StartJob(Job::kDetecting);
  QMetaObject::invokeMethod(worker_, "Detect", Qt::QueuedConnection,
                            Q_ARG(boresight::ui::DetectRequest, request));
}

void FlightSessionModel::OnDetected(int job, std::shared_ptr<const PlaneSet> planes) {
  OnWorkerStopped(job);
  if (!IsCurrent(job)) return;
  planes_ = std::move(planes);
  association_ = planes_->association;
  selected_plane_ = -1;
  picked_planes_.clear();
  FinishJob();
  RefreshPlaneAttributes();
  emit planesChanged();
  emit displayChanged(false);
  emit selectionChanged();
  if (!planes_->beam_split && !pending_decisions_.empty()) ApplyPendingDecisions();
  if (!planes_->note.empty()) emit notice(QString::fromStdString(planes_->note));
  if (planes_->planes.empty()) {
    emit notice(
        tr("No planes were found in any flight line. Lower the minimum points or raise "
           "the distance threshold, or check that the flight covers buildings or "
           "other flat surfaces."));
  } else if (association_.groups.empty()) {
    emit notice(
        tr("Planes were found but none is shared by two flight lines. Raise the "
           "association thresholds, or correct the initial extrinsics until opposite "
           "lines come together."));
  }
  if (run_after_detection_ && pending_decisions_.empty()) {
    run_after_detection_ = false;
    detection_pending_ = false;  // the calibration detects its planes itself
    RunCalibration();
    return;
  }
  if (detection_pending_) RequestDetection();
}

// --- calibration -----------------------------------------------------------------------------

void FlightSessionModel::RunCalibration() {
  if (!flight_) {
    emit errorOccurred(tr("Nothing to calibrate"),
                       tr("Open a flight first (File > Open, or File > Open demo)."));
    return;
  }
  if (!pending_decisions_.empty()) {
    // Manual decisions taken on beam-group planes: run once they are applied to the planes of
    // whole lines, so that the run uses them.
    run_after_detection_ = true;
    emit statusMessage(
        tr("The calibration starts once your plane decisions are applied to "
           "the planes of whole lines…"));
    if (!busy()) RequestDetection();
    return;
  }
  if (busy()) {
    if (job_ == Job::kDetecting) {
      // The calibration detects planes itself: drop the preview detection (only it: the
      // calibration's request, queued next, has a later job number).
      worker_->Cancel(job_id_);
      detection_pending_ = false;
      FinishJob();
    } else {
      emit errorOccurred(tr("Busy"), tr("Wait for the running job to finish, or cancel it."));
      return;
    }
  }
  try {
    options_.Check();
  } catch (const Error& e) {
    emit errorOccurred(tr("Invalid options"), QString::fromUtf8(e.what()));
    return;
  }
  detect_timer_->stop();
  CalibrateRequest request;
  request.flight = flight_->prepared;
  request.initial = extrinsics_;
  request.options = options_;  // copied: the panels may change options_ during the run
  request.manual = manual_;
  last_run_manual_ = manual_;
  request.job = StartJob(Job::kCalibrating);
  emit calibrationStarted();
  QMetaObject::invokeMethod(worker_, "Calibrate", Qt::QueuedConnection,
                            Q_ARG(boresight::ui::CalibrateRequest, request));
}

void FlightSessionModel::OnCalibrated(int job, std::shared_ptr<const CalibrationResult> result,
                                      std::shared_ptr<const SolverTrace> trace) {
  OnWorkerStopped(job);
  if (!IsCurrent(job)) return;
  result_ = std::move(result);
  trace_ = std::move(trace);
  result_is_summary_ = false;
  FinishJob();
  emit calibrationFinished();
  if (!result_->usable) {
    emit errorOccurred(tr("Calibration not usable"), QString::fromStdString(result_->message));
  }
  if (detection_pending_) RequestDetection();  // asked for during the run
}

void FlightSessionModel::OnFailed(int job, const QString& what, const QString& message) {
  OnWorkerStopped(job);
  if (!IsCurrent(job)) return;
  const Job failed_job = job_;
  run_after_detection_ = false;
  FinishJob();
  pending_session_.reset();
  QString advice;
  if (failed_job == Job::kLoading) {
    advice = tr("\n\nCheck the manifest and the files it names, then open it again.");
  } else if (failed_job == Job::kCalibrating) {
    advice = tr("\n\nCheck the planes (Planes tab) and the options, then run again.");
  }
  emit errorOccurred(tr("%1 failed").arg(what), message + advice);
  if (detection_pending_) RequestDetection();
}

void FlightSessionModel::OnCancelled(int job, const QString& what) {
  OnWorkerStopped(job);
  if (!IsCurrent(job)) return;
  // Cancelled from elsewhere than Cancel() (a replaced job, as the preview detection that a
  // calibration replaces).
  FinishJob();
  pending_session_.reset();
  emit jobCancelled(what);
}

}  // namespace boresight::ui

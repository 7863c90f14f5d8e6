// FlightSessionModel: its files (File menu): sessions, the calibration file and the flight's
// georeferenced points.
#include <QDir>
#include <QFileInfo>

#include "core/pipeline/calibration_io.h"
#include "core/util/error.h"
#include "ui/model/flight_session_model.h"
#include "ui/model/session_file.h"
#include "ui/model/strip_qa_model.h"
#include "ui/worker/session_worker.h"

namespace boresight::ui {

void FlightSessionModel::SaveSession(const QString& path) {
  if (!flight_) throw Error("there is no flight open to save a session of");
  SessionFile session;
  session.manifest_path = flight_->manifest_path;
  session.options = options_;
  session.initial = extrinsics_;
  session.manual = manual_;
  session.result = result_;
  session.trace = trace_;
  session.result_is_summary = result_is_summary_;
  session.profile = strip_qa_->section();
  WriteSessionFile(path, session);
  saved_manual_ = manual_;
}

void FlightSessionModel::OpenSession(const QString& path) {
  SessionFile session;
  try {
    session = ReadSessionFile(path);
  } catch (const Error& e) {
    emit errorOccurred(tr("Cannot open session"),
                       tr("%1\n\nChoose a session file saved by boresight-studio.")
                           .arg(QString::fromUtf8(e.what())));
    return;
  }
  if (busy()) {
    emit errorOccurred(tr("Busy"), tr("Wait for the running job to finish, or cancel it."));
    return;
  }
  const QString manifest = session.manifest_path;
  const PipelineOptions options = session.options;
  pending_session_ = std::make_unique<SessionFile>(std::move(session));
  options_ = options;  // the flight is segmented with the session's options
  if (manifest == DemoManifestPath() && !QFileInfo::exists(manifest)) {
    OpenDemo();
  } else {
    OpenFlight(manifest);
  }
  if (!busy()) pending_session_.reset();
}

void FlightSessionModel::ExportCalibration(const QString& path) const {
  if (!result_) throw Error("there is no calibration to export: run one first (Calibration > Run)");
  if (!result_->usable) {
    throw Error("the last calibration is not usable, so no calibration file is written: " +
                result_->message);
  }
  if (result_is_summary_) {
    throw Error(
        "this result was restored from a session file of an earlier version, which kept only a "
        "summary; run the calibration again (Calibration > Run calibration), then export");
  }
  WriteCalibrationYaml(*result_, path.toStdString());
}

void FlightSessionModel::ExportPoints(const QString& dir, const QString& format) {
  if (!flight_) {
    emit errorOccurred(tr("Cannot export points"), tr("Open a flight first."));
    return;
  }
  if (busy()) {
    emit errorOccurred(tr("Busy"), tr("Wait for the running job to finish, or cancel it."));
    return;
  }
  ExportPointsRequest request;
  request.manifest_path = flight_->manifest_path;
  const bool calibrated = result_ != nullptr && result_->usable;
  request.body_from_lidar = calibrated ? result_->estimate : extrinsics_;
  request.lidar_time_offset_s =
      calibrated ? result_->lidar_time_offset_s : flight_->prepared->manifest.lidar_time_offset_s;
  request.options.out_dir = QDir(dir).absolutePath().toStdString();
  request.options.format = format.toStdString();
  request.options.segmentation = options_.segmentation;
  request.options.load.min_range_m = options_.line_cloud.min_range_m;
  request.options.load.max_range_m = options_.line_cloud.max_range_m;
  try {
    request.options.Check();
  } catch (const Error& e) {
    emit errorOccurred(tr("Cannot export points"), QString::fromUtf8(e.what()));
    return;
  }
  request.job = StartJob(Job::kExporting);
  emit statusMessage(calibrated ? tr("Exporting with the calibrated extrinsics…")
                                : tr("Exporting with the current (uncalibrated) extrinsics…"));
  QMetaObject::invokeMethod(worker_, "ExportPoints", Qt::QueuedConnection,
                            Q_ARG(boresight::ui::ExportPointsRequest, request));
}

void FlightSessionModel::OnPointsExported(int job, const QString& report) {
  OnWorkerStopped(job);
  if (!IsCurrent(job)) return;
  FinishJob();
  emit pointsExported(report);
}

}  // namespace boresight::ui

// FlightSessionModel: exporting the flight's georeferenced points (File > Export points).
#include <QDir>

#include "core/util/error.h"
#include "ui/model/flight_session_model.h"
#include "ui/worker/session_worker.h"

namespace boresight::ui {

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

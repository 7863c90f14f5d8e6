#include "ui/model/strip_qa_model.h"

#include <QTimer>
#include <cmath>

#include "ui/model/flight_session_model.h"
#include "ui/worker/session_worker.h"

namespace boresight::ui {

StripQaModel::StripQaModel(FlightSessionModel* session, SessionWorker* worker)
    : QObject(session), session_(session), worker_(worker) {
  qRegisterMetaType<StripQaRequest>();
  qRegisterMetaType<std::shared_ptr<const StripQaResult>>();
  profile_options_.max_points = 40000;  // per profile, for drawing
  connect(worker_, &SessionWorker::stripQaComputed, this, &StripQaModel::OnComputed);
  connect(worker_, &SessionWorker::stripQaFailed, this, [this](int id, const QString& message) {
    if (id != requested_) return;
    answered_ = id;
    emit failed(message);
  });
  extrinsics_timer_ = new QTimer(this);
  extrinsics_timer_->setSingleShot(true);
  extrinsics_timer_->setInterval(800);
  connect(extrinsics_timer_, &QTimer::timeout, this, [this] { Request(true, true); });
  connect(session_, &FlightSessionModel::calibrationFinished, this,
          [this] { Request(true, true); });
  connect(session_, &FlightSessionModel::extrinsicsChanged, this, [this] {
    if (!session_->has_flight()) return;
    bool same = true;
    for (int i = 0; i < 6; ++i) same = same && session_->extrinsics()[i] == last_initial_[i];
    if (!same) extrinsics_timer_->start();
  });
}

bool StripQaModel::SetSection(const ProfileSection& section) {
  if (!section.Valid()) return false;
  section_ = section;
  emit sectionChanged();
  Request(false, true);
  return true;
}

bool StripQaModel::SetMapOptions(const StripDifferenceOptions& options) {
  try {
    options.Check();
  } catch (const std::exception&) {
    return false;
  }
  map_options_ = options;
  Request(true, false);
  return true;
}

ProfileSection StripQaModel::DefaultSection() const {
  ProfileSection section;
  const LoadedFlight* flight = session_->flight();
  if (flight == nullptr) return section;
  const std::vector<Eigen::Vector3f>& points = session_->display_cloud().points_m;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3f& p : points) centre += p.head<2>().cast<double>();
  if (!points.empty()) centre /= static_cast<double>(points.size());
  centre += session_->display_origin().head<2>();
  const double heading_rad = flight->segmentation.lines.empty()
                                 ? 0.0
                                 : flight->segmentation.lines[0].heading_deg * M_PI / 180.0;
  // Heading is clockwise from north: the line runs along (sin h, cos h) in (east, north);
  // the section crosses it.
  const Eigen::Vector2d across(std::cos(heading_rad), -std::sin(heading_rad));
  section.a_m = centre - 30.0 * across;
  section.b_m = centre + 30.0 * across;
  section.width_m = 2.0;
  return section;
}

void StripQaModel::OnFlightLoaded(const std::optional<ProfileSection>& saved_section) {
  extrinsics_timer_->stop();
  map_initial_.reset();
  map_calibrated_.reset();
  profile_initial_.reset();
  profile_calibrated_.reset();
  section_ = saved_section && saved_section->Valid() ? *saved_section : DefaultSection();
  emit sectionChanged();
  emit mapsChanged();
  emit profilesChanged();
  Request(true, true);
}

void StripQaModel::Request(bool map, bool profile) {
  const LoadedFlight* flight = session_->flight();
  if (flight == nullptr) return;
  StripQaRequest request;
  request.id = ++requested_;
  request.clouds = flight->clouds;
  request.initial = session_->extrinsics();
  last_initial_ = request.initial;
  const CalibrationResult* result = session_->result();
  request.has_calibrated = result != nullptr;
  if (result != nullptr) {
    request.calibrated = result->estimate;
    // A summary (version 1 session) has no time offset: the clouds' poses are kept.
    if (!session_->result_is_summary()) {
      request.time_offset_correction_s =
          result->lidar_time_offset_s - flight->prepared->manifest.lidar_time_offset_s;
    }
  }
  // A request computes what this one asks for and what the superseded one still owed.
  pending_map_ = pending_map_ || map;
  pending_profile_ = pending_profile_ || profile;
  request.compute_map = pending_map_;
  request.map_options = map_options_;
  request.compute_profile = pending_profile_ && section_.Valid();
  request.section = section_;
  request.profile_options = profile_options_;
  worker_->SupersedeStripQa(request.id);
  QMetaObject::invokeMethod(worker_, "ComputeStripQa", Qt::QueuedConnection,
                            Q_ARG(boresight::ui::StripQaRequest, request));
}

void StripQaModel::OnComputed(std::shared_ptr<const StripQaResult> result) {
  if (result->id != requested_) return;  // superseded
  answered_ = result->id;
  pending_map_ = pending_profile_ = false;
  if (result->map_initial) {
    map_initial_ = result->map_initial;
    map_calibrated_ = result->map_calibrated;
    last_map_seconds_ = result->map_seconds;
    emit mapsChanged();
  }
  if (result->profile_initial) {
    profile_initial_ = result->profile_initial;
    profile_calibrated_ = result->profile_calibrated;
    last_profile_seconds_ = result->profile_seconds;
    emit profilesChanged();
  }
}

}  // namespace boresight::ui

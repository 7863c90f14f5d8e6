#pragma once
// The strip-alignment QA of the open flight: the strip-difference map and the profile along a
// section, each with the initial (tuned) extrinsics and, once there is a calibration, with the
// calibrated ones. Computed by the session's worker thread (SessionWorker::ComputeStripQa),
// again whenever the flight, the calibration, the initial extrinsics, the section or the map's
// cell size change; a newer request supersedes a running one. Owned by FlightSessionModel.

#include <QObject>
#include <QString>
#include <memory>
#include <optional>

#include "ui/model/strip_qa_types.h"

class QTimer;

namespace boresight::ui {

class FlightSessionModel;
class SessionWorker;

class StripQaModel : public QObject {
  Q_OBJECT

 public:
  StripQaModel(FlightSessionModel* session, SessionWorker* worker);

  // A request is being computed (or waits behind the worker's running job).
  bool busy() const { return requested_ != answered_; }

  const ProfileSection& section() const { return section_; }
  // Sets the section (local ENU plan points, width) and recomputes the profiles. Invalid
  // sections are refused (false).
  bool SetSection(const ProfileSection& section);
  const ProfileOptions& profile_options() const { return profile_options_; }
  const StripDifferenceOptions& map_options() const { return map_options_; }
  bool SetMapOptions(const StripDifferenceOptions& options);  // false: refused (bad values)

  // The last results (null until computed; calibrated ones null without a calibration).
  std::shared_ptr<const StripDifferenceMap> map_initial() const { return map_initial_; }
  std::shared_ptr<const StripDifferenceMap> map_calibrated() const { return map_calibrated_; }
  std::shared_ptr<const Profile> profile_initial() const { return profile_initial_; }
  std::shared_ptr<const Profile> profile_calibrated() const { return profile_calibrated_; }
  double last_map_seconds() const { return last_map_seconds_; }
  double last_profile_seconds() const { return last_profile_seconds_; }

  // Called by the session when a flight has loaded: the section saved with the session, or a
  // default one across the first line through the cloud's middle; computes everything.
  void OnFlightLoaded(const std::optional<ProfileSection>& saved_section);
  // A default section for the open flight: 60 m across the first line's heading through the
  // middle of the displayed cloud, 2 m wide.
  ProfileSection DefaultSection() const;

 signals:
  void sectionChanged();
  void mapsChanged();
  void profilesChanged();
  void failed(const QString& message);

 private:
  void Request(bool map, bool profile);
  void OnComputed(std::shared_ptr<const StripQaResult> result);

  FlightSessionModel* session_;
  SessionWorker* worker_;
  QTimer* extrinsics_timer_ = nullptr;  // recompute a while after the last extrinsic edit
  ProfileSection section_;
  ProfileOptions profile_options_;
  StripDifferenceOptions map_options_;
  Extrinsics last_initial_;   // of the last request
  bool pending_map_ = false;  // asked for and not yet answered
  bool pending_profile_ = false;
  int requested_ = 0;  // id of the last request
  int answered_ = 0;   // id of the last request answered (or failed)
  std::shared_ptr<const StripDifferenceMap> map_initial_, map_calibrated_;
  std::shared_ptr<const Profile> profile_initial_, profile_calibrated_;
  double last_map_seconds_ = 0.0;
  double last_profile_seconds_ = 0.0;
};

}  // namespace boresight::ui

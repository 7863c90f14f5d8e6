// FlightSessionModel: the user's manual plane decisions (group, split, exclude) and the
// re-association they cause. Split from flight_session_model.cc to keep each file short.

#include <QStringList>
#include <algorithm>
#include <map>
#include <set>

#include "core/util/error.h"
#include "ui/model/flight_session_model.h"

namespace boresight::ui {

void FlightSessionModel::Reassociate() {
  if (!planes_) return;
  try {
    // With the thresholds the detection's round uses (the calibration's first round).
    association_ = AssociatePlanes(planes_->planes, planes_->association_options, manual_,
                                   planes_->association_flight_line_of);
  } catch (const Error& e) {
    emit errorOccurred(tr("Manual association"),
                       tr("%1\nThe last change was undone.").arg(QString::fromUtf8(e.what())));
    return;
  }
  RefreshPlaneAttributes();
  emit planesChanged();
  emit displayChanged(false);
}

bool FlightSessionModel::EnsureWholeLinePlanes(PendingDecision decision) {
  if (!planes_ || !planes_->beam_split) return true;
  // The calibration then detects per whole line: so does the app, and the decision is applied
  // to the whole-line planes once they are detected (ApplyPendingDecisions).
  pending_decisions_.push_back(std::move(decision));
  whole_lines_ = true;
  RequestDetection();
  emit statusMessage(
      tr("Detecting planes per whole flight line to apply your decision (manual decisions name "
         "planes of whole lines, as the calibration uses them)…"));
  return false;
}

PlaneFootprint FlightSessionModel::FootprintOf(int plane) const {
  const DetectedPlane& p = planes_->planes[static_cast<std::size_t>(plane)];
  return PlaneFootprint{planes_->FlightLineOf(p.line_id), p};
}

std::vector<PlaneFootprint> FlightSessionModel::FootprintsOfGroup(int group) const {
  std::vector<PlaneFootprint> out;
  for (const PlaneGroup& g : association_.groups) {
    if (g.id != group) continue;
    for (const PlaneRef& ref : g.members) {
      const int p = PlaneOfRef(ref);
      if (p >= 0) out.push_back(FootprintOf(p));
    }
  }
  return out;
}

int FlightSessionModel::MatchFootprint(const PlaneFootprint& footprint) const {
  if (!flight_ || !planes_ || planes_->beam_split) return -1;
  for (const LineCloud& cloud : *flight_->clouds) {
    if (cloud.line.id != footprint.flight_line) continue;
    PlaneMatchOptions options;
    // As loose as the detection that found the whole-line planes (first-round thresholds).
    options.max_distance_m =
        std::max(options.max_distance_m, planes_->detection.distance_threshold_m);
    options.max_normal_angle_deg =
        std::max(options.max_normal_angle_deg, planes_->association_options.max_normal_angle_deg);
    return MatchPlane(footprint, cloud, planes_->extrinsics, planes_->planes, options);
  }
  return -1;
}

void FlightSessionModel::ApplyPendingDecisions() {
  const std::vector<PendingDecision> decisions = std::move(pending_decisions_);
  pending_decisions_.clear();
  QStringList lost;
  auto map_all = [&](const std::vector<PlaneFootprint>& footprints) {
    std::vector<int> out;
    for (const PlaneFootprint& f : footprints) {
      const int p = MatchFootprint(f);
      if (p < 0) {
        lost << tr("plane %1 of line %2").arg(f.plane.plane_index).arg(f.flight_line);
      } else if (std::find(out.begin(), out.end(), p) == out.end()) {
        out.push_back(p);
      }
    }
    return out;
  };
  int last_plane = -1;
  QString done;
  for (const PendingDecision& d : decisions) {
    const std::vector<int> planes = map_all(d.planes);
    if (planes.empty()) continue;
    last_plane = planes.front();
    const PlaneRef ref = RefOfPlane(planes.front());
    switch (d.kind) {
      case PendingDecision::Kind::kExclude:
        ExcludePlane(planes.front());
        done = tr("Excluded plane %1 of line %2").arg(ref.plane_index).arg(ref.line_id);
        break;
      case PendingDecision::Kind::kAddToGroup: {
        // The group it joins: the whole-line group holding most of the old group's planes.
        std::vector<int> members = map_all(d.group);
        std::map<int, int> votes;
        for (int m : members) {
          if (GroupOfPlane(m) >= 0) ++votes[GroupOfPlane(m)];
        }
        const auto best =
            std::max_element(votes.begin(), votes.end(),
                             [](const auto& a, const auto& b) { return a.second < b.second; });
        if (best != votes.end()) {
          AddPlaneToGroup(planes.front(), best->first);
        } else {
          members.push_back(planes.front());
          GroupPlanes(members);
        }
        done = tr("Added plane %1 of line %2 to a group").arg(ref.plane_index).arg(ref.line_id);
        break;
      }
      case PendingDecision::Kind::kGroup:
        GroupPlanes(planes);
        done = tr("Grouped %1 planes").arg(planes.size());
        break;
      case PendingDecision::Kind::kSplit: {
        std::vector<PlaneRef> refs;
        for (int p : planes) refs.push_back(RefOfPlane(p));
        SplitPlanes(refs);
        done = tr("Split a group of %1 planes").arg(refs.size());
        break;
      }
    }
  }
  if (last_plane >= 0) SelectPlane(last_plane);
  if (!done.isEmpty()) {
    emit statusMessage(tr("%1 (planes detected per whole line).").arg(done));
  }
  if (!lost.isEmpty()) {
    emit notice(tr("No plane detected per whole line covers %1 that you picked per beam group, "
                   "so that part of your decision is not applied: pick it again among the "
                   "whole-line planes.")
                    .arg(lost.join(", ")));
  }
}

void FlightSessionModel::AddPlaneToGroup(int plane, int group) {
  if (!planes_ || plane < 0 || plane >= static_cast<int>(planes_->planes.size())) return;
  if (!EnsureWholeLinePlanes(
          {PendingDecision::Kind::kAddToGroup, {FootprintOf(plane)}, FootprintsOfGroup(group)})) {
    return;
  }
  const ManualAssociations before = manual_;
  std::vector<PlaneRef> members;
  for (const PlaneGroup& g : association_.groups) {
    if (g.id == group) members = g.members;
  }
  boresight::AddPlaneToGroup(&manual_, RefOfPlane(plane), members);
  Reassociate();
  if (association_.groups.empty() && !before.empty()) manual_ = before;
}

void FlightSessionModel::GroupPlanes(const std::vector<int>& planes) {
  if (!planes_ || planes.size() < 2) return;
  PendingDecision decision{PendingDecision::Kind::kGroup, {}, {}};
  for (int p : planes) {
    if (p >= 0 && p < static_cast<int>(planes_->planes.size())) {
      decision.planes.push_back(FootprintOf(p));
    }
  }
  if (!EnsureWholeLinePlanes(std::move(decision))) return;
  std::vector<PlaneRef> refs;
  for (int p : planes) {
    if (p >= 0 && p < static_cast<int>(planes_->planes.size())) refs.push_back(RefOfPlane(p));
  }
  boresight::GroupPlanes(&manual_, std::move(refs));
  Reassociate();
}

void FlightSessionModel::SplitGroup(int group) {
  if (!planes_) return;
  if (!EnsureWholeLinePlanes({PendingDecision::Kind::kSplit, FootprintsOfGroup(group), {}})) {
    return;
  }
  for (const PlaneGroup& g : association_.groups) {
    if (g.id == group) {
      SplitPlanes(g.members);
      return;
    }
  }
}

void FlightSessionModel::SplitPlanes(const std::vector<PlaneRef>& members) {
  boresight::SplitPlanes(&manual_, members);
  Reassociate();
}

void FlightSessionModel::ExcludePlane(int plane) {
  if (!planes_ || plane < 0 || plane >= static_cast<int>(planes_->planes.size())) return;
  if (!EnsureWholeLinePlanes({PendingDecision::Kind::kExclude, {FootprintOf(plane)}, {}})) {
    return;
  }
  boresight::ExcludePlane(&manual_, RefOfPlane(plane));
  Reassociate();
}

void FlightSessionModel::ClearManualAssociations() {
  manual_ = ManualAssociations();
  pending_decisions_.clear();
  run_after_detection_ = false;
  if (whole_lines_ || (planes_ && !planes_->beam_split && options_.beam_groups > 1)) {
    // Without manual decisions the calibration detects per beam group again: show that.
    whole_lines_ = false;
    RequestDetection();
    return;
  }
  Reassociate();
}

}  // namespace boresight::ui

// FlightSessionModel: the displayed subset of the line clouds (decimation, georeferencing,
// plane colours, the trajectory and the heading chart) and the extrinsic slider's preview.
// Split from flight_session_model.cc to keep each file short.

#include <QElapsedTimer>
#include <QTimer>
#include <algorithm>
#include <cmath>
#include <map>

#include "core/util/parallel.h"
#include "ui/model/flight_session_model.h"

namespace boresight::ui {

// --- display ---------------------------------------------------------------------------------

void FlightSessionModel::SetMaxDisplayPoints(std::size_t max_points) {
  max_display_points_ = std::max<std::size_t>(1000, max_points);
  if (flight_) RebuildDisplay(false);
}

std::vector<Eigen::Vector3f> FlightSessionModel::DisplayPositions(
    const Extrinsics& extrinsics) const {
  double ignored_ms = 0.0;
  return GeoreferenceDisplay(extrinsics, 1, &ignored_ms);
}

std::vector<Eigen::Vector3f> FlightSessionModel::GeoreferenceDisplay(const Extrinsics& extrinsics,
                                                                     std::size_t stride,
                                                                     double* milliseconds) const {
  QElapsedTimer timer;
  timer.start();
  std::vector<Eigen::Vector3f> all;
  if (flight_) {
    // Each line into its own slice, the lines side by side (the same values in any order).
    const std::vector<LineCloud>& clouds = *flight_->clouds;
    std::vector<std::size_t> begin(clouds.size() + 1, 0);
    for (std::size_t c = 0; c < clouds.size(); ++c)
      begin[c + 1] = begin[c] + DisplayPointCount(clouds[c], display_stride_[c] * stride);
    all.resize(begin.back());
    const Rigid3d body_from_lidar = extrinsics.ToBodyFromLidar();
    ForEachInParallel(clouds.size(), 0, [&](std::size_t c, std::size_t) {
      GeoreferenceLineForDisplay(clouds[c], body_from_lidar, display_origin_m_,
                                 display_stride_[c] * stride, all.data() + begin[c]);
    });
  }
  *milliseconds = static_cast<double>(timer.nsecsElapsed()) * 1e-6;
  return all;
}

void FlightSessionModel::RebuildDisplay(bool reset_camera) {
  display_ = DisplayCloud();
  display_stride_.clear();
  display_line_begin_.clear();
  if (!flight_) {
    emit displayChanged(reset_camera);
    return;
  }
  const std::vector<LineCloud>& clouds = *flight_->clouds;
  std::size_t total = 0;
  for (const LineCloud& c : clouds) total += c.points.size();
  display_.total_points = total;
  const std::size_t stride =
      std::max<std::size_t>(1, (total + max_display_points_ - 1) / max_display_points_);
  // The origin: the trajectory's mean position, so floats keep millimetres.
  display_origin_m_.setZero();
  const auto& positions = flight_->trajectory.position_local_m;
  for (const Eigen::Vector3d& p : positions) display_origin_m_ += p;
  if (!positions.empty()) display_origin_m_ /= static_cast<double>(positions.size());
  display_origin_m_.z() = 0.0;
  for (const LineCloud& c : clouds) {
    display_stride_.push_back(stride);
    display_line_begin_.push_back(display_.line_id.size());
    for (std::size_t i = 0; i < c.points.size(); i += stride) {
      display_.line_id.push_back(c.line.id);
      display_.intensity.push_back(c.points[i].intensity);
    }
  }
  display_line_begin_.push_back(display_.line_id.size());
  preview_settle_timer_->stop();
  display_.points_m = GeoreferenceDisplay(extrinsics_, 1, &last_georeference_ms_);
  display_.plane_id.assign(display_.points_m.size(), -1);
  display_.group_id.assign(display_.points_m.size(), -1);
  RefreshPlaneAttributes();
  emit displayChanged(reset_camera);
}

void FlightSessionModel::RefreshPlaneAttributes() {
  std::fill(display_.plane_id.begin(), display_.plane_id.end(), -1);
  std::fill(display_.group_id.begin(), display_.group_id.end(), -1);
  if (!flight_ || !planes_) return;
  std::map<int, std::size_t> cloud_of_line;
  for (std::size_t c = 0; c < flight_->clouds->size(); ++c) {
    cloud_of_line[(*flight_->clouds)[c].line.id] = c;
  }
  for (std::size_t p = 0; p < planes_->planes.size(); ++p) {
    const DetectedPlane& plane = planes_->planes[p];
    const auto it = cloud_of_line.find(planes_->FlightLineOf(plane.line_id));
    if (it == cloud_of_line.end()) continue;
    const std::size_t c = it->second;
    const std::size_t stride = display_stride_[c];
    const std::size_t begin = display_line_begin_[c];
    const std::size_t end = display_line_begin_[c + 1];
    const int group = GroupOfPlane(static_cast<int>(p));
    // Plane points may be a sparse subset of the cloud (voxel downsampling before RANSAC): each
    // marks the displayed point that stands for its stretch of `stride` cloud points.
    for (std::uint32_t index : plane.point_indices) {
      const std::size_t d = begin + index / stride;
      if (d >= end) continue;
      display_.plane_id[d] = static_cast<int>(p);
      display_.group_id[d] = group;
    }
  }
}

DisplayTrajectory FlightSessionModel::display_trajectory() const {
  DisplayTrajectory out;
  if (!flight_) return out;
  const TrajectorySamples& t = flight_->trajectory;
  for (std::size_t i = 0; i < t.time_s.size(); ++i) {
    out.positions_m.push_back((t.position_local_m[i] - display_origin_m_).cast<float>());
    const double time_gps = t.time_s[i] + t.start_time_gps_sow;
    int line_id = -1;
    for (const FlightLine& line : flight_->segmentation.lines) {
      if (line.Contains(time_gps)) {
        line_id = line.id;
        break;
      }
    }
    out.line_id.push_back(line_id);
  }
  return out;
}

HeadingChartData FlightSessionModel::heading_chart_data() const {
  HeadingChartData out;
  if (!flight_) return out;
  const TrajectorySamples& t = flight_->trajectory;
  out.time_s = t.time_s;
  out.heading_deg = t.heading_deg;
  out.height_m = t.height_m;
  for (const FlightLine& line : flight_->segmentation.lines) {
    out.lines.push_back(LineSpan{line.id, line.begin_time_gps_sow - t.start_time_gps_sow,
                                 line.end_time_gps_sow - t.start_time_gps_sow});
  }
  return out;
}

// --- the slider's preview --------------------------------------------------------------------

void FlightSessionModel::EditExtrinsics(const Extrinsics& extrinsics) {
  const std::size_t stride = preview_stride();
  if (stride <= 1 || !flight_) {
    SetExtrinsics(extrinsics);
    return;
  }
  extrinsics_ = extrinsics;
  preview_positions_ = GeoreferenceDisplay(extrinsics_, stride, &last_preview_georeference_ms_);
  preview_index_.clear();
  preview_index_.reserve(preview_positions_.size());
  const std::vector<LineCloud>& clouds = *flight_->clouds;
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    const std::size_t n = DisplayPointCount(clouds[c], display_stride_[c] * stride);
    for (std::size_t j = 0; j < n; ++j) {
      preview_index_.push_back(static_cast<std::uint32_t>(display_line_begin_[c] + j * stride));
    }
  }
  emit displayPreviewMoved();
  preview_settle_timer_->start();
  emit extrinsicsChanged();
  ScheduleDetection();
}

void FlightSessionModel::SetLastDrawMs(double draw_ms) { last_draw_ms_ = std::max(0.0, draw_ms); }

std::size_t FlightSessionModel::preview_stride() const {
  const double cost_ms = last_georeference_ms_ + last_draw_ms_;
  if (display_.points_m.empty() || cost_ms <= preview_budget_ms_) return 1;
  return static_cast<std::size_t>(std::ceil(cost_ms / preview_budget_ms_));
}

void FlightSessionModel::SetPreviewBudgetMs(double budget_ms) {
  preview_budget_ms_ = budget_ms > 0.0 ? budget_ms : kPreviewBudgetMs;
}

bool FlightSessionModel::preview_pending() const { return preview_settle_timer_->isActive(); }

void FlightSessionModel::MoveDisplay() {
  preview_settle_timer_->stop();
  if (!flight_ || display_.points_m.empty()) return;
  display_.points_m = GeoreferenceDisplay(extrinsics_, 1, &last_georeference_ms_);
  emit displayMoved();
}

}  // namespace boresight::ui

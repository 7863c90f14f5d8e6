#pragma once
// The profile tab (core/qa/profile.h): the section A -> B and its width (spin boxes, or two
// clicks in the 3D view), and the points in the slice as along-track distance and height,
// coloured by flight line, with the initial extrinsics (above) and the calibrated ones (below)
// on the same axes, or (Show: line-pair distances) the distance between each pair of lines'
// surfaces along it, per along-track bin; the median of each pair in the text.

#include <Eigen/Core>
#include <QImage>
#include <QString>
#include <QWidget>
#include <memory>

#include "core/qa/profile.h"

class QChart;
class QChartView;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;

namespace boresight::ui {

// The median line-pair distances, "0–1: +84.2 → +0.4 cm; ..." (before → after when
// `calibrated` is given), or why there are none.
QString ProfilePairsText(const Profile* initial, const Profile* calibrated);

class ProfileView : public QWidget {
  Q_OBJECT

 public:
  explicit ProfileView(QWidget* parent = nullptr);

  // Shows `section` in the spin boxes (no signal).
  void SetSection(const ProfileSection& section);
  ProfileSection section() const;  // as the spin boxes say
  // Shows `section` and emits sectionEdited, as editing the spin boxes does.
  void ApplySection(const ProfileSection& section);
  // Null profiles: none computed; a null calibrated one: no calibration.
  void SetProfiles(std::shared_ptr<const Profile> initial,
                   std::shared_ptr<const Profile> calibrated);

  // Two clicks in the 3D view set A, then B (MainWindow forwards them while picking()).
  void StartPicking();
  bool picking() const { return picked_ >= 0; }
  void AddPickedPoint(const Eigen::Vector2d& plan_m);  // local ENU (east, north), m

  // Points (false) or the per-bin line-pair distances (true) in the charts.
  void ShowDistances(bool distances);
  bool showing_distances() const { return distances_; }

  // What is drawn (tests, report): points or distance samples of a chart.
  int drawn_points(bool calibrated) const;
  QString summary_text() const;
  QChartView* chart_view(bool calibrated) const { return calibrated ? after_view_ : before_view_; }
  QImage Picture() const;  // both charts, one above the other

 signals:
  void sectionEdited(const boresight::ProfileSection& section);

 private:
  void Redraw();
  void Fill(QChart* chart, const Profile* profile, const QString& title, double y_min, double y_max,
            double length_m);
  void EmitSection();

  QDoubleSpinBox* a_east_ = nullptr;
  QDoubleSpinBox* a_north_ = nullptr;
  QDoubleSpinBox* b_east_ = nullptr;
  QDoubleSpinBox* b_north_ = nullptr;
  QDoubleSpinBox* width_ = nullptr;
  QPushButton* pick_ = nullptr;
  QComboBox* shown_ = nullptr;
  bool distances_ = false;
  QLabel* summary_ = nullptr;
  QChartView* before_view_ = nullptr;
  QChartView* after_view_ = nullptr;
  std::shared_ptr<const Profile> initial_;
  std::shared_ptr<const Profile> calibrated_;
  int picked_ = -1;  // -1: not picking; 0: waiting for A; 1: for B
  Eigen::Vector2d picked_a_ = Eigen::Vector2d::Zero();
};

}  // namespace boresight::ui

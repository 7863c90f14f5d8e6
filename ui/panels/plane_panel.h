#pragma once
// The detected planes and their association groups: a table of groups (lines involved,
// points, normal, residual RMS) and the manual decisions: add the selected plane (picked in
// the 3D view) to a group, split a group, exclude a plane, clear the manual decisions.

#include <QWidget>

class QLabel;
class QPushButton;
class QTableWidget;

namespace boresight::ui {

class FlightSessionModel;

class PlanePanel : public QWidget {
  Q_OBJECT

 public:
  explicit PlanePanel(FlightSessionModel* model, QWidget* parent = nullptr);

  QTableWidget* group_table() const { return groups_; }
  int selected_group() const;  // group id of the selected row, -1 when none
  void SelectGroupRow(int row);

  // A manual group shows "(manual)" after its number.
  enum Column { kGroup, kLines, kPlanes, kPoints, kNormal, kRms, kColumnCount };

 public slots:
  void AddSelectedPlaneToGroup();
  void GroupPickedPlanes();
  void SplitSelectedGroup();
  void ExcludeSelectedPlane();

 private:
  void Refresh();
  void RefreshSelection();

  FlightSessionModel* model_;
  QLabel* summary_ = nullptr;
  QLabel* selection_ = nullptr;
  QTableWidget* groups_ = nullptr;
  QPushButton* add_ = nullptr;
  QPushButton* new_group_ = nullptr;
  QPushButton* split_ = nullptr;
  QPushButton* exclude_ = nullptr;
  QPushButton* clear_ = nullptr;
};

}  // namespace boresight::ui

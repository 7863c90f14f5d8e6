#include "ui/panels/plane_panel.h"

#include <QGridLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <cmath>
#include <set>

#include "ui/model/flight_session_model.h"

namespace boresight::ui {

PlanePanel::PlanePanel(FlightSessionModel* model, QWidget* parent)
    : QWidget(parent), model_(model) {
  auto* layout = new QVBoxLayout(this);
  summary_ = new QLabel(tr("No planes yet."), this);
  summary_->setWordWrap(true);
  layout->addWidget(summary_);
  groups_ = new QTableWidget(0, kColumnCount, this);
  groups_->setHorizontalHeaderLabels(
      {tr("group"), tr("lines"), tr("planes"), tr("points"), tr("normal (E, N, U)"), tr("RMS")});
  groups_->verticalHeader()->setVisible(false);
  groups_->setSelectionBehavior(QAbstractItemView::SelectRows);
  groups_->setSelectionMode(QAbstractItemView::SingleSelection);
  groups_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  groups_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  groups_->horizontalHeader()->setStretchLastSection(true);
  layout->addWidget(groups_, 1);

  selection_ = new QLabel(this);
  selection_->setWordWrap(true);
  layout->addWidget(selection_);
  auto* buttons = new QGridLayout();
  add_ = new QPushButton(tr("Add picked plane to group"), this);
  add_->setToolTip(tr("Click a plane in the 3D view, select a group in the table, then add."));
  new_group_ = new QPushButton(tr("Group picked planes"), this);
  new_group_->setToolTip(
      tr("Ctrl-click planes of different lines in the 3D view, then make "
         "them one group."));
  split_ = new QPushButton(tr("Split group"), this);
  split_->setToolTip(tr("Keep the planes of the selected group apart."));
  exclude_ = new QPushButton(tr("Exclude picked plane"), this);
  clear_ = new QPushButton(tr("Clear manual decisions"), this);
  buttons->addWidget(add_, 0, 0);
  buttons->addWidget(new_group_, 0, 1);
  buttons->addWidget(split_, 1, 0);
  buttons->addWidget(exclude_, 1, 1);
  buttons->addWidget(clear_, 2, 0, 1, 2);
  layout->addLayout(buttons);

  connect(add_, &QPushButton::clicked, this, &PlanePanel::AddSelectedPlaneToGroup);
  connect(new_group_, &QPushButton::clicked, this, &PlanePanel::GroupPickedPlanes);
  connect(split_, &QPushButton::clicked, this, &PlanePanel::SplitSelectedGroup);
  connect(exclude_, &QPushButton::clicked, this, &PlanePanel::ExcludeSelectedPlane);
  connect(clear_, &QPushButton::clicked, model_, &FlightSessionModel::ClearManualAssociations);
  connect(model_, &FlightSessionModel::planesChanged, this, &PlanePanel::Refresh);
  connect(model_, &FlightSessionModel::selectionChanged, this, &PlanePanel::RefreshSelection);
  connect(groups_, &QTableWidget::itemSelectionChanged, this, &PlanePanel::RefreshSelection);
  Refresh();
}

int PlanePanel::selected_group() const {
  const QList<QTableWidgetItem*> items = groups_->selectedItems();
  if (items.isEmpty()) return -1;
  const QTableWidgetItem* id = groups_->item(items.front()->row(), kGroup);
  return id ? id->data(Qt::UserRole).toInt() : -1;
}

void PlanePanel::SelectGroupRow(int row) { groups_->selectRow(row); }

void PlanePanel::Refresh() {
  const int keep = selected_group();
  groups_->setRowCount(0);
  const PlaneSet* planes = model_->planes();
  if (planes == nullptr) {
    summary_->setText(model_->has_flight() ? tr("Detecting planes…") : tr("No flight open."));
    RefreshSelection();
    return;
  }
  const AssociationResult& association = model_->association();
  std::set<int> flight_lines;
  for (const PlaneDetectionResult& d : planes->detections) {
    flight_lines.insert(planes->FlightLineOf(d.line_id));
  }
  const QString how =
      planes->beam_split ? tr("detected per beam group (%1 groups of adjacent beams per line)")
                               .arg(planes->beam_groups)
      : model_->manual().empty() && model_->options().beam_groups > 1
          ? tr("detected per whole line for picking manual decisions (Clear manual decisions "
               "goes back to beam groups)")
          : tr("detected per whole line");
  summary_->setText(tr("%1 planes in %2 lines, %3 as the calibration's first round "
                       "(distance threshold %4 cm); %5 association groups, %6 planes in no "
                       "group; %7 manual groups, %8 excluded, %9 splits.")
                        .arg(planes->planes.size())
                        .arg(flight_lines.size())
                        .arg(how)
                        .arg(planes->detection.distance_threshold_m * 100, 0, 'f', 1)
                        .arg(association.groups.size())
                        .arg(association.dropped.size())
                        .arg(model_->manual().groups.size())
                        .arg(model_->manual().excluded.size())
                        .arg(model_->manual().splits.size()));
  groups_->setRowCount(static_cast<int>(association.groups.size()));
  int row = 0;
  for (const PlaneGroup& g : association.groups) {
    std::set<int> lines;
    std::size_t points = 0;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    double rms2 = 0.0;
    for (const PlaneRef& ref : g.members) {
      const int p = model_->PlaneOfRef(ref);
      if (p < 0) continue;
      const DetectedPlane& plane = planes->planes[p];
      lines.insert(planes->FlightLineOf(ref.line_id));
      points += plane.point_indices.size();
      // Normals may point either way: align to the first before averaging.
      const double sign = normal.dot(plane.normal_in_local) < 0 ? -1.0 : 1.0;
      normal += sign * plane.normal_in_local;
      rms2 += plane.rms_m * plane.rms_m * plane.point_indices.size();
    }
    if (normal.norm() > 0) normal.normalize();
    QStringList line_names;
    for (int l : lines) line_names << QString::number(l);
    auto* id = new QTableWidgetItem(g.manual ? tr("%1 (manual)").arg(g.id) : QString::number(g.id));
    id->setData(Qt::UserRole, g.id);
    groups_->setItem(row, kGroup, id);
    groups_->setItem(row, kLines, new QTableWidgetItem(line_names.join(", ")));
    groups_->setItem(row, kPlanes, new QTableWidgetItem(QString::number(g.members.size())));
    groups_->setItem(row, kPoints, new QTableWidgetItem(QString::number(points)));
    groups_->setItem(row, kNormal,
                     new QTableWidgetItem(QStringLiteral("%1, %2, %3")
                                              .arg(normal.x(), 0, 'f', 2)
                                              .arg(normal.y(), 0, 'f', 2)
                                              .arg(normal.z(), 0, 'f', 2)));
    const double rms = points > 0 ? std::sqrt(rms2 / points) : 0.0;
    groups_->setItem(row, kRms,
                     new QTableWidgetItem(QStringLiteral("%1 cm").arg(rms * 100, 0, 'f', 2)));
    if (g.id == keep) groups_->selectRow(row);
    ++row;
  }
  RefreshSelection();
}

void PlanePanel::RefreshSelection() {
  const int plane = model_->selected_plane();
  const PlaneSet* planes = model_->planes();
  if (planes != nullptr && plane >= 0) {
    const DetectedPlane& p = planes->planes[plane];
    const int group = model_->GroupOfPlane(plane);
    const QString where =
        planes->beam_split ? tr("line %1, beam group %2")
                                 .arg(planes->FlightLineOf(p.line_id))
                                 .arg(planes->beam_group_of.at(static_cast<std::size_t>(p.line_id)))
                           : tr("line %1").arg(p.line_id);
    selection_->setText(tr("Picked: plane %1 of %2, %3 points, RMS %4 cm, %5.")
                            .arg(p.plane_index)
                            .arg(where)
                            .arg(p.point_indices.size())
                            .arg(p.rms_m * 100, 0, 'f', 2)
                            .arg(group >= 0 ? tr("in group %1").arg(group) : tr("in no group")));
  } else {
    selection_->setText(tr("Click a plane in the 3D view to pick it; ctrl-click adds more."));
  }
  add_->setEnabled(plane >= 0 && selected_group() >= 0);
  new_group_->setText(tr("Group picked planes (%1)").arg(model_->picked_planes().size()));
  new_group_->setEnabled(model_->picked_planes().size() >= 2);
  exclude_->setEnabled(plane >= 0);
  split_->setEnabled(selected_group() >= 0);
  clear_->setEnabled(!model_->manual().empty());
}

void PlanePanel::AddSelectedPlaneToGroup() {
  if (model_->selected_plane() < 0 || selected_group() < 0) return;
  model_->AddPlaneToGroup(model_->selected_plane(), selected_group());
}

void PlanePanel::GroupPickedPlanes() {
  if (model_->picked_planes().size() >= 2) model_->GroupPlanes(model_->picked_planes());
}

void PlanePanel::SplitSelectedGroup() {
  if (selected_group() >= 0) model_->SplitGroup(selected_group());
}

void PlanePanel::ExcludeSelectedPlane() {
  if (model_->selected_plane() >= 0) model_->ExcludePlane(model_->selected_plane());
}

}  // namespace boresight::ui

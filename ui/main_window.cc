#include "ui/main_window.h"

#include <QSplitter>
#include <QTabWidget>

#include "core/util/version.h"
#include "ui/charts/heading_chart.h"
#include "ui/view3d/cloud_view.h"

namespace boresight::ui {

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle(QStringLiteral("boresight-studio %1").arg(VersionString()));
  auto* splitter = new QSplitter(Qt::Horizontal, this);
  cloud_view_ = new CloudView(splitter);
  auto* tabs = new QTabWidget(splitter);
  heading_chart_ = new HeadingChart(tabs);
  tabs->addTab(heading_chart_, tr("Flight lines"));
  splitter->addWidget(cloud_view_);
  splitter->addWidget(tabs);
  splitter->setStretchFactor(0, 3);
  splitter->setStretchFactor(1, 2);
  setCentralWidget(splitter);
  resize(1200, 760);
}

MainWindow::~MainWindow() = default;

}  // namespace boresight::ui

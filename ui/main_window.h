#pragma once
// The main window: lays out the widgets of each concern and wires them to the session model.
// It owns no flight state (FlightSessionModel does) and runs no algorithm.

#include <QMainWindow>

namespace boresight::ui {

class CloudView;
class HeadingChart;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  CloudView* cloud_view() const { return cloud_view_; }
  HeadingChart* heading_chart() const { return heading_chart_; }

 private:
  CloudView* cloud_view_ = nullptr;
  HeadingChart* heading_chart_ = nullptr;
};

}  // namespace boresight::ui

#pragma once
// The live convergence of a calibration: cost and parameter step per solver iteration (all
// outer rounds in one run, numbered consecutively), and the point-to-plane residual quartiles
// (first quartile, median, third quartile, maximum) after each outer round. Points arrive at any
// rate; the charts repaint at most every `kRepaintIntervalMs` (about 15 per second).

#include <QWidget>
#include <vector>

#include "core/calibration/extrinsics_solver.h"
#include "core/pipeline/pipeline.h"

class QChartView;
class QLineSeries;
class QLogValueAxis;
class QValueAxis;
class QTimer;

namespace boresight::ui {

class ConvergenceChart : public QWidget {
  Q_OBJECT

 public:
  static constexpr int kRepaintIntervalMs = 66;

  explicit ConvergenceChart(QWidget* parent = nullptr);

  void Clear();
  void AddSolverIteration(int outer_iteration, const SolverIteration& iteration);
  void AddOuterIteration(const OuterIteration& iteration);

  // Solver iterations received (all rounds) and points in the cost series after the last flush.
  int iteration_count() const { return static_cast<int>(costs_.size()); }
  int plotted_cost_points() const;
  int plotted_rounds() const;
  int repaint_count() const { return repaint_count_; }
  void FlushNow();
  QChartView* cost_view() const { return cost_view_; }
  QChartView* residual_view() const { return residual_view_; }

 private:
  struct Point {
    int outer = 0;
    double cost = 0.0;
    double step = 0.0;
  };
  void Flush();

  QChartView* cost_view_ = nullptr;
  QChartView* residual_view_ = nullptr;
  QLineSeries* cost_series_ = nullptr;
  QLineSeries* step_series_ = nullptr;
  QLogValueAxis* cost_axis_ = nullptr;
  QLogValueAxis* step_axis_ = nullptr;
  QValueAxis* iteration_axis_ = nullptr;
  QLineSeries* q1_series_ = nullptr;
  QLineSeries* median_series_ = nullptr;
  QLineSeries* q3_series_ = nullptr;
  QLineSeries* max_series_ = nullptr;
  QValueAxis* residual_axis_ = nullptr;
  QValueAxis* round_axis_ = nullptr;
  QTimer* flush_timer_ = nullptr;
  std::vector<Point> costs_;
  std::vector<OuterIteration> rounds_;
  std::size_t flushed_costs_ = 0;
  std::size_t flushed_rounds_ = 0;
  int repaint_count_ = 0;
};

}  // namespace boresight::ui

#include "ui/charts/convergence_chart.h"

#include <QChart>
#include <QChartView>
#include <QLegend>
#include <QLineSeries>
#include <QLogValueAxis>
#include <QTimer>
#include <QVBoxLayout>
#include <QValueAxis>
#include <algorithm>
#include <cmath>

namespace boresight::ui {

namespace {
// Log axes need positive values.
double Positive(double v) { return std::max(v, 1e-12); }
}  // namespace

ConvergenceChart::ConvergenceChart(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);

  auto* cost_chart = new QChart();
  cost_chart->setTitle(tr("Solver convergence"));
  cost_chart->legend()->setAlignment(Qt::AlignBottom);
  cost_chart->setMargins(QMargins(4, 4, 4, 4));
  cost_series_ = new QLineSeries();
  cost_series_->setName(tr("cost (m²)"));
  cost_series_->setPointsVisible(true);
  step_series_ = new QLineSeries();
  step_series_->setName(tr("parameter step"));
  step_series_->setPen(QPen(QColor(220, 110, 40), 1.5, Qt::DashLine));
  cost_chart->addSeries(cost_series_);
  cost_chart->addSeries(step_series_);
  iteration_axis_ = new QValueAxis();
  iteration_axis_->setTitleText(tr("solver iteration (all rounds)"));
  iteration_axis_->setLabelFormat("%d");
  iteration_axis_->setRange(0, 10);
  cost_axis_ = new QLogValueAxis();
  cost_axis_->setTitleText(tr("cost"));
  cost_axis_->setLabelFormat("%.2g");
  cost_axis_->setRange(1e-3, 1);
  step_axis_ = new QLogValueAxis();
  step_axis_->setTitleText(tr("step norm"));
  step_axis_->setLabelFormat("%.0e");
  step_axis_->setMinorTickCount(0);
  step_axis_->setRange(1e-6, 1);
  cost_chart->addAxis(iteration_axis_, Qt::AlignBottom);
  cost_chart->addAxis(cost_axis_, Qt::AlignLeft);
  cost_chart->addAxis(step_axis_, Qt::AlignRight);
  cost_series_->attachAxis(iteration_axis_);
  cost_series_->attachAxis(cost_axis_);
  step_series_->attachAxis(iteration_axis_);
  step_series_->attachAxis(step_axis_);
  cost_view_ = new QChartView(cost_chart, this);
  cost_view_->setRenderHint(QPainter::Antialiasing);
  layout->addWidget(cost_view_, 3);

  auto* residual_chart = new QChart();
  residual_chart->setTitle(tr("Point-to-plane residuals after each round"));
  residual_chart->legend()->setAlignment(Qt::AlignBottom);
  residual_chart->setMargins(QMargins(4, 4, 4, 4));
  residual_axis_ = new QValueAxis();
  residual_axis_->setTitleText(tr("|residual| (cm)"));
  residual_axis_->setRange(0, 5);
  round_axis_ = new QValueAxis();
  round_axis_->setTitleText(tr("outer round"));
  round_axis_->setLabelFormat("%d");
  round_axis_->setTickType(QValueAxis::TicksDynamic);
  round_axis_->setTickAnchor(1.0);
  round_axis_->setTickInterval(1.0);
  round_axis_->setRange(0.5, 2.5);
  residual_chart->addAxis(residual_axis_, Qt::AlignLeft);
  residual_chart->addAxis(round_axis_, Qt::AlignBottom);
  auto add_series = [&](const QString& name, const QPen& pen) {
    auto* series = new QLineSeries();
    series->setName(name);
    series->setPen(pen);
    series->setPointsVisible(true);
    residual_chart->addSeries(series);
    series->attachAxis(round_axis_);
    series->attachAxis(residual_axis_);
    return series;
  };
  const QColor blue(40, 110, 200);
  max_series_ = add_series(tr("max"), QPen(QColor(150, 150, 150), 1.0, Qt::DotLine));
  q3_series_ = add_series(tr("3rd quartile"), QPen(blue, 1.5, Qt::DashLine));
  median_series_ = add_series(tr("median"), QPen(blue, 2.5));
  q1_series_ = add_series(tr("1st quartile"), QPen(blue, 1.5, Qt::DashLine));
  residual_view_ = new QChartView(residual_chart, this);
  residual_view_->setRenderHint(QPainter::Antialiasing);
  layout->addWidget(residual_view_, 2);

  flush_timer_ = new QTimer(this);
  flush_timer_->setSingleShot(true);
  flush_timer_->setInterval(kRepaintIntervalMs);
  connect(flush_timer_, &QTimer::timeout, this, &ConvergenceChart::Flush);
}

void ConvergenceChart::Clear() {
  costs_.clear();
  rounds_.clear();
  flushed_costs_ = flushed_rounds_ = 0;
  cost_series_->clear();
  step_series_->clear();
  for (QLineSeries* series : {q1_series_, median_series_, q3_series_, max_series_}) {
    series->clear();
  }
  round_axis_->setRange(0.5, 2.5);
  iteration_axis_->setRange(0, 10);
}

void ConvergenceChart::AddSolverIteration(int outer_iteration, const SolverIteration& iteration) {
  costs_.push_back(Point{outer_iteration, iteration.cost, iteration.step_norm});
  if (!flush_timer_->isActive()) flush_timer_->start();
}

void ConvergenceChart::AddOuterIteration(const OuterIteration& iteration) {
  rounds_.push_back(iteration);
  if (!flush_timer_->isActive()) flush_timer_->start();
}

int ConvergenceChart::plotted_cost_points() const {
  return static_cast<int>(cost_series_->count());
}
int ConvergenceChart::plotted_rounds() const { return static_cast<int>(median_series_->count()); }

void ConvergenceChart::FlushNow() {
  flush_timer_->stop();
  Flush();
}

void ConvergenceChart::Flush() {
  if (flushed_costs_ == costs_.size() && flushed_rounds_ == rounds_.size()) return;
  ++repaint_count_;
  QList<QPointF> new_costs, new_steps;
  for (std::size_t i = flushed_costs_; i < costs_.size(); ++i) {
    new_costs.append(QPointF(static_cast<double>(i), Positive(costs_[i].cost)));
    new_steps.append(QPointF(static_cast<double>(i), Positive(costs_[i].step)));
  }
  cost_series_->append(new_costs);
  step_series_->append(new_steps);
  flushed_costs_ = costs_.size();
  if (!costs_.empty()) {
    double lo = 1e300, hi = 0, step_lo = 1e300, step_hi = 0;
    for (const Point& p : costs_) {
      lo = std::min(lo, Positive(p.cost));
      hi = std::max(hi, Positive(p.cost));
      step_lo = std::min(step_lo, Positive(p.step));
      step_hi = std::max(step_hi, Positive(p.step));
    }
    iteration_axis_->setRange(0, std::max<double>(10, costs_.size()));
    cost_axis_->setRange(lo / 2, hi * 2);
    step_axis_->setRange(step_lo / 2, step_hi * 2);
  }
  double max_cm = 1.0;
  for (std::size_t i = flushed_rounds_; i < rounds_.size(); ++i) {
    const ResidualStatistics& r = rounds_[i].residuals;
    const double x = rounds_[i].index + 1;
    q1_series_->append(x, r.q1_m * 100);
    median_series_->append(x, r.median_m * 100);
    q3_series_->append(x, r.q3_m * 100);
    max_series_->append(x, r.q4_m * 100);
  }
  flushed_rounds_ = rounds_.size();
  for (const OuterIteration& round : rounds_) {
    max_cm = std::max(max_cm, round.residuals.q3_m * 100 * 1.5);
    max_cm = std::max(max_cm, std::min(round.residuals.q4_m * 100, round.residuals.q3_m * 400));
  }
  residual_axis_->setRange(0, max_cm);
  if (!rounds_.empty()) round_axis_->setRange(0.5, std::max<double>(2.5, rounds_.size() + 0.5));
}

}  // namespace boresight::ui

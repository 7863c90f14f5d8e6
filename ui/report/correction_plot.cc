#include "ui/report/correction_plot.h"

#include <algorithm>
#include <cmath>

namespace boresight::ui {
namespace {

// Plot area inside the SVG's 1040 x 300 view box.
constexpr double kLeft = 70, kTop = 24, kWidth = 940, kHeight = 220;

// The smallest 1, 2 or 5 x 10^k not below `value`.
double NiceCeil(double value) {
  const double power = std::pow(10.0, std::floor(std::log10(value)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= value * (1 - 1e-9)) return m * power;
  }
  return 10 * power;
}

QString Num(double v) { return QString::number(v, 'f', 1); }

// Runs of knots without a gap (longer than 1.5x the median spacing): the correction's pieces.
std::vector<std::pair<std::size_t, std::size_t>> Pieces(const std::vector<double>& t) {
  std::vector<double> steps;
  for (std::size_t k = 1; k < t.size(); ++k) steps.push_back(t[k] - t[k - 1]);
  double median = 0;
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                     steps.end());
    median = steps[steps.size() / 2];
  }
  std::vector<std::pair<std::size_t, std::size_t>> pieces;
  std::size_t begin = 0;
  for (std::size_t k = 1; k <= t.size(); ++k) {
    if (k == t.size() || t[k] - t[k - 1] > 1.5 * median) {
      pieces.push_back({begin, k});
      begin = k;
    }
  }
  return pieces;
}

}  // namespace

QString TrajectoryCorrectionSvg(const TrajectoryCorrection& c,
                                const std::vector<FlightLine>& lines) {
  if (c.empty() || c.knot_offsets_m.size() != c.knot_times_s.size()) return QString();
  double t0 = c.knot_times_s.front(), t1 = c.knot_times_s.back();
  for (const FlightLine& l : lines) {
    t0 = std::min(t0, l.begin_time_gps_sow);
    t1 = std::max(t1, l.end_time_gps_sow);
  }
  if (!(t1 > t0)) t1 = t0 + 1;
  double largest_cm = 1.0;
  for (std::size_t k = 0; k < c.knot_times_s.size(); ++k) {
    const double sigma = k < c.knot_sigma_m.size() ? c.knot_sigma_m[k] : 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      largest_cm = std::max(largest_cm, 100 * (std::abs(c.knot_offsets_m[k][axis]) + sigma));
    }
  }
  const double y_max = NiceCeil(largest_cm);
  auto x_of = [&](double t) { return kLeft + (t - t0) / (t1 - t0) * kWidth; };
  auto y_of = [&](double cm) { return kTop + (0.5 - 0.5 * cm / y_max) * kHeight; };

  QString svg = QStringLiteral(
      "<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 1040 300' width='100%' "
      "font-family='sans-serif' font-size='12' role='img' "
      "aria-label='INS position correction per knot'>");
  for (const FlightLine& l : lines) {
    const double x0 = x_of(l.begin_time_gps_sow), x1 = x_of(l.end_time_gps_sow);
    svg +=
        QStringLiteral(
            "<rect x='%1' y='%2' width='%3' height='%4' fill='#eef2fb'/>"
            "<text x='%5' y='%6' text-anchor='middle' fill='#667'>line %7</text>")
            .arg(Num(x0), Num(kTop), Num(x1 - x0), Num(kHeight), Num((x0 + x1) / 2), Num(kTop - 6))
            .arg(l.id);
  }
  // Axes: cm ticks at -max, -max/2, 0, max/2, max; seconds since the first line or knot.
  for (int k = -2; k <= 2; ++k) {
    const double cm = y_max * k / 2.0;
    svg += QStringLiteral(
               "<line x1='%1' x2='%2' y1='%3' y2='%3' stroke='%4'/>"
               "<text x='%5' y='%6' text-anchor='end'>%7 cm</text>")
               .arg(Num(kLeft), Num(kLeft + kWidth), Num(y_of(cm)),
                    k == 0 ? QStringLiteral("#888") : QStringLiteral("#ddd"), Num(kLeft - 6),
                    Num(y_of(cm) + 4), QString::number(cm, 'g', 3));
  }
  const double x_step = NiceCeil((t1 - t0) / 8);
  for (double s = 0; s <= t1 - t0 + 1e-9; s += x_step) {
    svg += QStringLiteral("<text x='%1' y='%2' text-anchor='middle'>%3</text>")
               .arg(Num(x_of(t0 + s)), Num(kTop + kHeight + 16), QString::number(s, 'g', 4));
  }
  svg += QStringLiteral("<text x='%1' y='%2' text-anchor='middle'>s since GPS time %3</text>")
             .arg(Num(kLeft + kWidth / 2), Num(kTop + kHeight + 34), QString::number(t0, 'f', 1));
  const auto pieces = Pieces(c.knot_times_s);
  // The knots' 1 sigma band around zero: a correction outside it is significant.
  if (c.knot_sigma_m.size() == c.knot_times_s.size()) {
    for (const auto& [begin, end] : pieces) {
      QString upper, lower;
      for (std::size_t k = begin; k < end; ++k) {
        upper += Num(x_of(c.knot_times_s[k])) + ',' + Num(y_of(100 * c.knot_sigma_m[k])) + ' ';
      }
      for (std::size_t k = end; k-- > begin;) {
        lower += Num(x_of(c.knot_times_s[k])) + ',' + Num(y_of(-100 * c.knot_sigma_m[k])) + ' ';
      }
      svg += QStringLiteral("<polygon points='%1%2' fill='#999' fill-opacity='0.25'/>")
                 .arg(upper, lower);
    }
  }
  const char* colours[3] = {"#d62728", "#1f77b4", "#2ca02c"};
  const char* names[3] = {"east", "north", "up"};
  for (int axis = 0; axis < 3; ++axis) {
    for (const auto& [begin, end] : pieces) {
      QString points;
      for (std::size_t k = begin; k < end; ++k) {
        points +=
            Num(x_of(c.knot_times_s[k])) + ',' + Num(y_of(100 * c.knot_offsets_m[k][axis])) + ' ';
      }
      svg += QStringLiteral(
                 "<polyline class='%1' points='%2' fill='none' stroke='%3' stroke-width='1.5'/>")
                 .arg(QString::fromLatin1(names[axis]), points.trimmed(),
                      QString::fromLatin1(colours[axis]));
    }
    svg += QStringLiteral("<text x='%1' y='%2' fill='%3'>%4</text>")
               .arg(Num(kLeft + 10 + axis * 70), Num(kTop + kHeight + 34),
                    QString::fromLatin1(colours[axis]), QString::fromLatin1(names[axis]));
  }
  svg += QStringLiteral("<text x='%1' y='%2' fill='#777'>grey: knot 1&sigma;</text></svg>")
             .arg(Num(kLeft + 220), Num(kTop + kHeight + 34));
  return svg;
}

QString TrajectoryCorrectionTableHtml(const TrajectoryCorrection& c) {
  if (c.lines.empty()) return QString();
  const bool attitude = !c.knot_attitude_deg.empty();
  QString html = QStringLiteral(
      "<table border='1' cellspacing='0' cellpadding='3'><tr><th>line</th><th>mean east</th>"
      "<th>mean north</th><th>mean up</th><th>largest</th><th>1&sigma;</th>");
  if (attitude) {
    html += QStringLiteral("<th>attitude about east</th><th>about north</th><th>about up</th>");
  }
  html += QStringLiteral("</tr>");
  auto mm = [](double m) {
    return QStringLiteral("<td>%1 mm</td>").arg(QString::number(1000 * m, 'f', 1));
  };
  auto deg = [](double d) {
    return QStringLiteral("<td>%1&deg;</td>").arg(QString::number(d, 'f', 4));
  };
  for (const TrajectoryCorrection::Line& l : c.lines) {
    html += QStringLiteral("<tr><td>%1</td>").arg(l.line_id) + mm(l.mean_m.x()) + mm(l.mean_m.y()) +
            mm(l.mean_m.z()) + mm(l.max_m) + mm(l.sigma_m);
    if (attitude) {
      html += deg(l.mean_attitude_deg.x()) + deg(l.mean_attitude_deg.y()) +
              deg(l.mean_attitude_deg.z());
    }
    html += QStringLiteral("</tr>");
  }
  return html + QStringLiteral("</table>");
}

}  // namespace boresight::ui

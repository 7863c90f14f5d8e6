// The HTML report draws the INS position correction: one polyline per axis and piece of
// knots, at the knots' values, the lines shaded, and a row per line in the table.

#include "ui/report/html_report.h"

#include <gtest/gtest.h>

#include <QRegularExpression>
#include <QStringList>

#include "tests/ui/gui_test_support.h"
#include "ui/panels/results_panel.h"
#include "ui/report/correction_plot.h"

namespace boresight::ui {
namespace {

// Two 60 s lines with knots every 10 s (a gap between them), east growing by 1 cm per knot.
CalibrationResult ResultWithCorrection() {
  CalibrationResult r;
  r.usable = true;
  r.flight_name = "two lines";
  for (int line = 0; line < 2; ++line) {
    FlightLine l;
    l.id = line;
    l.begin_time_gps_sow = 1000.0 + 100.0 * line;
    l.end_time_gps_sow = l.begin_time_gps_sow + 60.0;
    r.lines.push_back(l);
    for (int k = 0; k <= 6; ++k) {
      r.solve.trajectory.knot_times_s.push_back(l.begin_time_gps_sow + 10.0 * k);
      r.solve.trajectory.knot_offsets_m.push_back(Eigen::Vector3d(0.01 * k, -0.005, 0.002));
      r.solve.trajectory.knot_sigma_m.push_back(0.004);
    }
    TrajectoryCorrection::Line summary;
    summary.line_id = line;
    summary.mean_m = Eigen::Vector3d(0.03, -0.005, 0.002);
    summary.max_m = 0.06;
    summary.sigma_m = 0.004;
    r.solve.trajectory.lines.push_back(summary);
  }
  return r;
}

TEST(HtmlReportTest, DrawsTheInsCorrectionPerAxisAndLine) {
  testing::EnsureApplication();
  const CalibrationResult result = ResultWithCorrection();
  const QString html = BuildHtmlReport(result, QStringLiteral("flight.yaml"), {});
  EXPECT_TRUE(html.contains(QStringLiteral("<h2>INS position correction</h2>")));
  EXPECT_EQ(html.count(QStringLiteral("<svg")), 1);
  // Two pieces (the gap between the lines) per axis, seven knots each.
  for (const char* axis : {"east", "north", "up"}) {
    const QRegularExpression re(
        QStringLiteral("<polyline class='%1' points='([^']*)'").arg(QString::fromLatin1(axis)));
    auto it = re.globalMatch(html);
    int pieces = 0;
    while (it.hasNext()) {
      EXPECT_EQ(it.next().captured(1).split(' ').size(), 7) << axis;
      ++pieces;
    }
    EXPECT_EQ(pieces, 2) << axis;
  }
  // East rises: 6 cm at the last knot, the top of a +-10 cm axis (0.25 of the height above
  // the middle: y = 24 + 0.2 * 220); the first knot is at the zero line (y = 134).
  const QRegularExpression east(QStringLiteral("<polyline class='east' points='([^']*)'"));
  const QStringList first_piece = east.match(html).captured(1).split(' ');
  EXPECT_EQ(first_piece.front(), QStringLiteral("70.0,134.0"));
  EXPECT_TRUE(first_piece.back().endsWith(QStringLiteral(",68.0")))
      << first_piece.back().toStdString();
  EXPECT_TRUE(html.contains(QStringLiteral(">line 1</text>")));
  EXPECT_TRUE(html.contains(QStringLiteral("<td>1</td><td>30.0 mm</td><td>-5.0 mm</td>")));
}

// With the attitude correction the table gains the mean rotation per line, in degrees.
TEST(HtmlReportTest, TableShowsTheAttitudeCorrectionPerLine) {
  testing::EnsureApplication();
  CalibrationResult result = ResultWithCorrection();
  EXPECT_FALSE(TrajectoryCorrectionTableHtml(result.solve.trajectory).contains("about up"));
  TrajectoryCorrection& t = result.solve.trajectory;
  t.knot_attitude_deg.assign(t.knot_times_s.size(), Eigen::Vector3d(0.001, -0.002, 0.004));
  t.lines[1].mean_attitude_deg = Eigen::Vector3d(0.0012, -0.0021, 0.0043);
  const QString table = TrajectoryCorrectionTableHtml(t);
  EXPECT_TRUE(table.contains(QStringLiteral("<th>about up</th>")));
  EXPECT_TRUE(table.contains(QStringLiteral(
      "<td>4.0 mm</td><td>0.0012&deg;</td><td>-0.0021&deg;</td><td>0.0043&deg;</td></tr>")))
      << table.toStdString();
}

// The results panel's quality list says how the LiDAR clock was checked, when it was.
TEST(HtmlReportTest, ResultsPanelShowsTheLidarClockCheck) {
  testing::EnsureApplication();
  CalibrationResult result = ResultWithCorrection();
  EXPECT_FALSE(QualityHtml(result).contains(QStringLiteral("LiDAR clock")));
  result.lidar_clock_check = "$GPRMC fixes: 58 compared, 0.0 m (median) from the trajectory";
  EXPECT_TRUE(QualityHtml(result).contains(QStringLiteral(
      "<li>LiDAR clock: $GPRMC fixes: 58 compared, 0.0 m (median) from the trajectory</li>")));
}

// A parameter the INS trajectory limits says so in the report's table (its advice column) and
// in the results panel's quality text, the summary's closing sentence included.
TEST(HtmlReportTest, TheInsTrajectorysShareReachesTheReportAndThePanel) {
  testing::EnsureApplication();
  CalibrationResult result = ResultWithCorrection();
  const QString note = QStringLiteral("yaw: its formal 1 sigma is 6.4 times what an exact INS");
  EXPECT_FALSE(ResultTableHtml(result).contains(note));
  EXPECT_FALSE(QualityHtml(result).contains(QStringLiteral("trajectory.position_error_sigma_m")));
  result.solve.observability.parameters[2].trajectory_inflation = 6.4;
  result.solve.observability.parameters[2].trajectory_note = note.toStdString();
  EXPECT_TRUE(ResultTableHtml(result).contains(note));
  EXPECT_TRUE(QualityHtml(result).contains(note));
  EXPECT_TRUE(QualityHtml(result).contains(QStringLiteral("trajectory.position_error_sigma_m")));
  EXPECT_TRUE(BuildHtmlReport(result, QStringLiteral("flight.yaml"), {}).contains(note));
}

TEST(HtmlReportTest, NoCorrectionNoPlot) {
  testing::EnsureApplication();
  CalibrationResult result = ResultWithCorrection();
  result.solve.trajectory = TrajectoryCorrection();
  const QString html = BuildHtmlReport(result, QStringLiteral("flight.yaml"), {});
  EXPECT_FALSE(html.contains(QStringLiteral("INS position correction")));
  EXPECT_FALSE(html.contains(QStringLiteral("<svg")));
  EXPECT_TRUE(TrajectoryCorrectionSvg(result.solve.trajectory, result.lines).isEmpty());
}

}  // namespace
}  // namespace boresight::ui

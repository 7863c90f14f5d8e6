#include "tests/ui/gui_test_support.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QThread>
#include <cmath>
#include <set>

namespace boresight::ui::testing {

void EnsureApplication() {
  if (QApplication::instance() != nullptr) return;
  static int argc = 1;
  static char name[] = "boresight_ui_test";
  static char* argv[] = {name, nullptr};
  static QApplication* app = new QApplication(argc, argv);
  QApplication::setOrganizationName("boresight-test");
  QApplication::setApplicationName("boresight-studio-test");
  (void)app;
}

bool WaitUntil(const std::function<bool()>& done, int timeout_ms) {
  QElapsedTimer timer;
  timer.start();
  while (!done()) {
    if (timer.elapsed() > timeout_ms) return done();
    QApplication::processEvents(QEventLoop::AllEvents, 20);
    QThread::msleep(5);
  }
  return true;
}

void Pump(int ms) {
  QElapsedTimer timer;
  timer.start();
  while (timer.elapsed() < ms) {
    QApplication::processEvents(QEventLoop::AllEvents, 10);
    QThread::msleep(2);
  }
}

double GreyStdDev(const QImage& image) {
  if (image.isNull()) return 0.0;
  double sum = 0.0, sum2 = 0.0;
  const QImage rgb = image.convertToFormat(QImage::Format_RGB888);
  const std::size_t n = static_cast<std::size_t>(rgb.width()) * rgb.height();
  for (int y = 0; y < rgb.height(); ++y) {
    const uchar* row = rgb.constScanLine(y);
    for (int x = 0; x < rgb.width(); ++x) {
      const double g = 0.299 * row[3 * x] + 0.587 * row[3 * x + 1] + 0.114 * row[3 * x + 2];
      sum += g;
      sum2 += g * g;
    }
  }
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sum2 / n - mean * mean));
}

int DistinctColors(const QImage& image) {
  std::set<int> colors;
  const QImage rgb = image.convertToFormat(QImage::Format_RGB888);
  for (int y = 0; y < rgb.height(); ++y) {
    const uchar* row = rgb.constScanLine(y);
    for (int x = 0; x < rgb.width(); ++x) {
      colors.insert(((row[3 * x] >> 3) << 10) | ((row[3 * x + 1] >> 3) << 5) |
                    (row[3 * x + 2] >> 3));
    }
  }
  return static_cast<int>(colors.size());
}

}  // namespace boresight::ui::testing

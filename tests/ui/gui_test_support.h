#pragma once
// Helpers shared by the GUI tests: one QApplication for the whole executable, waiting for
// the event loop, and image statistics.

#include <QImage>
#include <functional>

namespace boresight::ui::testing {

// Creates the QApplication on first use (tests run under xvfb-run).
void EnsureApplication();
// Processes events until `done` returns true or `timeout_ms` passes; returns done().
bool WaitUntil(const std::function<bool()>& done, int timeout_ms);
// Processes events for `ms` milliseconds.
void Pump(int ms);
// Standard deviation of the grey level over all pixels (0 for a uniform image).
double GreyStdDev(const QImage& image);
// Number of distinct colours in a coarse (5 bits per channel) histogram.
int DistinctColors(const QImage& image);

}  // namespace boresight::ui::testing

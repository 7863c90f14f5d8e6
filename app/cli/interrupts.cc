#include "app/cli/interrupts.h"

#include <signal.h>

#include <csignal>

#include "core/util/atomic_file.h"

namespace boresight::cli {
namespace {

volatile std::sig_atomic_t g_interrupt = 0;

extern "C" void OnInterrupt(int signal_number) {
  if (g_interrupt != 0) {
    RemoveStagedFilesFromSignalHandler();
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
    return;
  }
  g_interrupt = signal_number;
}

}  // namespace

void InstallInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &action, nullptr);
}

int InterruptSignal() { return g_interrupt; }

const char* SignalName(int signal_number) {
  switch (signal_number) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
  }
  return "a signal";
}

}  // namespace boresight::cli

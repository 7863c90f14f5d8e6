#pragma once
// SIGINT, SIGTERM and SIGHUP for the long-running subcommands: the first one asks the run to
// stop (InterruptSignal() becomes non-zero; the command polls it and writes nothing
// incomplete); a second one ends the process at once, removing the temporary files of
// outputs being written (RemoveStagedFilesFromSignalHandler, core/util/atomic_file.h).

namespace boresight::cli {

void InstallInterruptHandlers();
int InterruptSignal();  // the first signal received, 0 for none
const char* SignalName(int signal_number);

}  // namespace boresight::cli

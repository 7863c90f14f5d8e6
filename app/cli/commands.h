#pragma once
// Subcommands of the `boresight` command line. Each Add*Command registers one
// subcommand on `app`; when it runs, it stores its process exit code in *exit_code.
// Errors the user can fix are printed to stderr as one clear message (exit code 1).

#include <CLI/CLI.hpp>

namespace boresight::cli {

void AddSimulateCommand(CLI::App& app, int* exit_code);
void AddCalibrateCommand(CLI::App& app, int* exit_code);
void AddInfoCommand(CLI::App& app, int* exit_code);
void AddExportCommand(CLI::App& app, int* exit_code);
void AddOptionsCommand(CLI::App& app, int* exit_code);

}  // namespace boresight::cli

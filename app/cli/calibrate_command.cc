#include "app/cli/commands.h"

#include <iostream>

namespace boresight::cli {

// Placeholder until the calibrate pipeline lands: says so plainly and fails.
void AddCalibrateCommand(CLI::App& app, int* exit_code) {
  auto* sub = app.add_subcommand("calibrate", "(not available yet in this build)");
  sub->allow_extras();
  sub->callback([exit_code] {
    std::cerr << "boresight calibrate: not available yet in this build\n";
    *exit_code = 3;
  });
}

}  // namespace boresight::cli

#include "app/cli/commands.h"

#include <iostream>

namespace boresight::cli {

// Placeholder until the simulate pipeline lands: says so plainly and fails.
void AddSimulateCommand(CLI::App& app, int* exit_code) {
  auto* sub = app.add_subcommand("simulate", "(not available yet in this build)");
  sub->allow_extras();
  sub->callback([exit_code] {
    std::cerr << "boresight simulate: not available yet in this build\n";
    *exit_code = 3;
  });
}

}  // namespace boresight::cli

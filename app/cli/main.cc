// boresight — command-line entry point.
#include <iostream>

#include <CLI/CLI.hpp>

#include "app/cli/commands.h"
#include "core/util/error.h"
#include "core/util/version.h"

int main(int argc, char** argv) {
  CLI::App app{
      "boresight — target-free LiDAR <-> INS/GNSS calibration (boresight angles and lever "
      "arm) from an ordinary survey flight.\n"
      "Extrinsics are body_from_lidar: p_body = R_body_from_lidar * p_lidar + lever_arm_body,\n"
      "body x forward / y right / z down, angles Z-Y-X (roll, pitch, yaw) in degrees."};
  app.set_version_flag("--version", std::string("boresight ") + boresight::VersionString());
  app.require_subcommand(1);
  int exit_code = 0;
  boresight::cli::AddSimulateCommand(app, &exit_code);
  boresight::cli::AddCalibrateCommand(app, &exit_code);
  boresight::cli::AddInfoCommand(app, &exit_code);
  boresight::cli::AddExportCommand(app, &exit_code);
  boresight::cli::AddOptionsCommand(app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const boresight::Error& e) {
    std::cerr << "boresight: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "boresight: unexpected error: " << e.what() << "\n";
    return 2;
  }
  return exit_code;
}

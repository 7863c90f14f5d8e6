#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "core/pipeline/point_export.h"
#include "core/sim/flight_export.h"
#include "core/sim/simulator.h"
#include "core/util/error.h"

namespace boresight::cli {
namespace {

// Prints the stage and percentage to stderr, at most a few times per second.
class StderrProgress : public ProgressSink {
 public:
  void Update(const std::string& stage, double fraction) override {
    const auto now = std::chrono::steady_clock::now();
    if (stage == last_stage_ && now - last_print_ < std::chrono::milliseconds(500)) return;
    last_stage_ = stage;
    last_print_ = now;
    std::cerr << "  " << stage;
    if (fraction >= 0) std::cerr << " " << static_cast<int>(100.0 * fraction) << "%";
    std::cerr << "\n";
  }

 private:
  std::string last_stage_;
  std::chrono::steady_clock::time_point last_print_;
};

// Every knob with its value in `options` and its meaning.
std::string KnobList(const SimulationOptions& options) {
  std::string text;
  for (const SimulationKnob& knob : SimulationKnobs(options)) {
    text += "  " + knob.name + " = " + knob.value + " — " + knob.help + "\n";
  }
  return text;
}

}  // namespace

void AddSimulateCommand(CLI::App& app, int* exit_code) {
  auto* sub = app.add_subcommand(
      "simulate",
      "Simulate a calibration flight: writes lidar.pcap (VLP-16), trajectory.out (SBET), "
      "flight.yaml and truth.yaml into --out");
  struct Args {
    std::string scenario;
    std::string out_dir;
    long long seed = -1;
    double scale = 0.0;
    std::vector<std::string> sets;
    bool list_knobs = false;
    std::vector<std::string> also;
    bool las = false;
  };
  auto args = std::make_shared<Args>();
  std::string names;
  for (const auto& n : ScenarioNames()) names += (names.empty() ? "" : ", ") + n;
  sub->add_option("--scenario", args->scenario, "Scenario: " + names);
  sub->add_option("--out", args->out_dir, "Output folder (created if missing)");
  sub->add_option("--seed", args->seed, "Noise random seed (default: the scenario's, 1)");
  sub->add_option("--scale", args->scale,
                  "Multiplies the line lengths: shorter/longer flight, fewer/more points");
  sub->add_option("--set", args->sets, "Set a knob, key=value (repeatable); see --list-knobs");
  sub->add_option("--also", args->also,
                  "Also write the flight in a robotics format, in --out/<format>/ with its own "
                  "flight.yaml (repeatable): pcd-sweeps (PCD sweeps + pose text), ros1-bag "
                  "(VelodyneScan + Odometry), ros1-bag-points (PointCloud2 + TF), ros2-bag and "
                  "ros2-bag-points (the same as ROS 2 bags)")
      ->check(CLI::IsMember(
          {"pcd-sweeps", "ros1-bag", "ros1-bag-points", "ros2-bag", "ros2-bag-points"}));
  sub->add_flag("--las", args->las,
                "Also write the flight's LAS strips as processing software would (georeferenced "
                "with the initial extrinsics, UTM, one LAS 1.4 file per line) into DIR/las/, "
                "with their manifest DIR/flight_las.yaml");
  sub->add_flag("--list-knobs", args->list_knobs,
                "List the knobs --set accepts with the values of --scenario (default demo), then "
                "exit");
  sub->callback([args, exit_code] {
    try {
      if (args->list_knobs) {
        const std::string scenario = args->scenario.empty() ? "demo" : args->scenario;
        SimulationOptions options = ScenarioOptions(scenario);
        if (args->seed >= 0) options.seed = static_cast<std::uint64_t>(args->seed);
        std::cout << "Knobs for --set (key=value), with the values of scenario " << scenario
                  << ":\n"
                  << KnobList(options);
        *exit_code = 0;
        return;
      }
      if (args->scenario.empty() || args->out_dir.empty()) {
        throw Error("simulate needs --scenario NAME and --out DIR");
      }
      SimulationOptions options = ScenarioOptions(args->scenario);
      if (args->seed >= 0) options.seed = static_cast<std::uint64_t>(args->seed);
      if (args->scale != 0.0) options.scale = args->scale;
      for (const std::string& set : args->sets) {
        const auto eq = set.find('=');
        if (eq == std::string::npos || eq == 0) {
          throw Error("--set expects key=value, got '" + set + "'");
        }
        SetSimulationKnob(set.substr(0, eq), set.substr(eq + 1), &options);
      }
      options.Check();
      std::cerr << "boresight simulate: scenario " << options.scenario << ", seed " << options.seed
                << ", scale " << options.scale << "\n";
      StderrProgress progress;
      const SimulationSummary summary = SimulateFlight(options, args->out_dir, &progress);
      std::cout << summary.BriefReport() << "\n";
      const int gps_week = ReadSimulationTruth(summary.truth_path).gps_week;
      for (const std::string& format : args->also) {
        const std::string out = args->out_dir + "/" + format;
        FlightExportSummary exported;
        if (format == "pcd-sweeps") {
          FlightExportOptions export_options;
          export_options.gps_week = gps_week;
          exported = ExportFlightAsPcdSweeps(summary.manifest_path, out, export_options, &progress);
        } else {
          RosBagExportOptions export_options;
          export_options.gps_week = gps_week;
          export_options.velodyne_scan = format == "ros1-bag" || format == "ros2-bag";
          export_options.tf = format == "ros1-bag-points" || format == "ros2-bag-points";
          export_options.ros2 = format == "ros2-bag" || format == "ros2-bag-points";
          exported = ExportFlightAsRosBag(summary.manifest_path, out, export_options, &progress);
        }
        std::cout << "  " << format << ": " << exported.manifest_path << " (" << exported.sweeps
                  << (format == "ros1-bag" || format == "ros2-bag" ? " scans" : " sweeps") << ", "
                  << exported.trajectory_records << " poses)\n";
      }
      if (args->las) {
        const std::string las_manifest = args->out_dir + "/flight_las.yaml";
        const ExportResult strips =
            WriteLasFlight(summary.manifest_path, args->out_dir + "/las", las_manifest, &progress);
        std::cout << strips.BriefReport() << "\nwrote " << las_manifest << "\n";
      }
      *exit_code = 0;
    } catch (const Error& e) {
      std::cerr << "boresight simulate: error: " << e.what() << "\n";
      *exit_code = 1;
    }
  });
}

}  // namespace boresight::cli

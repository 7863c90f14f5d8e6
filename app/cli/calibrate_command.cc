#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "app/cli/interrupts.h"
#include "core/flight/flight.h"
#include "core/pipeline/calibration_io.h"
#include "core/pipeline/pipeline.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight::cli {
namespace {

// Prints stage changes and round summaries to stderr, throttled.
class ConsoleObserver : public CalibrationObserver {
 public:
  bool IsCancelRequested() const override { return InterruptSignal() != 0; }
  std::string stage() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_stage_;
  }
  void Update(const std::string& stage, double fraction) override {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (stage == last_stage_ && now - last_print_ < std::chrono::seconds(2)) return;
    last_stage_ = stage;
    last_print_ = now;
    if (fraction >= 0) {
      std::fprintf(stderr, "  %s (%.0f%%)\n", stage.c_str(), 100.0 * fraction);
    } else {
      std::fprintf(stderr, "  %s\n", stage.c_str());
    }
  }
  void OnLines(const std::vector<FlightLine>& lines) override {
    std::fprintf(stderr, "  %zu flight lines\n", lines.size());
    for (const FlightLine& l : lines) {
      std::fprintf(stderr, "    line %d: %.1f s, heading %.1f deg, height %.1f m, %zu points\n",
                   l.id, l.DurationS(), l.heading_deg, l.height_m, l.point_count);
    }
  }
  void OnOuterIteration(const OuterIteration& it) override {
    std::fprintf(
        stderr,
        "  round %d: %zu planes%s, %zu groups, %zu points (%zu from turns), %d iterations, "
        "residual rms %.1f mm; roll %.4f pitch %.4f yaw %.4f deg, lever %.4f %.4f %.4f "
        "m, time offset %.3f ms\n",
        it.index + 1, it.planes_detected, it.planes_refitted ? " (refitted)" : "", it.groups,
        it.points_used, it.turn_points_used, it.solver_iterations, it.residuals.rms_m * 1000,
        it.estimate.roll_deg, it.estimate.pitch_deg, it.estimate.yaw_deg, it.estimate.x_m,
        it.estimate.y_m, it.estimate.z_m, it.lidar_time_offset_s * 1000);
    if (std::isfinite(it.scanned_lidar_time_offset_s)) {
      std::fprintf(stderr, "    (the time offset scan started this round's solve at %.3f ms)\n",
                   it.scanned_lidar_time_offset_s * 1000);
    }
  }

 private:
  mutable std::mutex mutex_;
  std::string last_stage_;
  std::chrono::steady_clock::time_point last_print_;
};

}  // namespace

void AddCalibrateCommand(CLI::App& app, int* exit_code) {
  auto* sub = app.add_subcommand(
      "calibrate", "Calibrate body_from_lidar (boresight angles and lever arm) from a flight");
  struct Args {
    std::string manifest;
    std::string out;
    std::string report;
    std::string options_file;
    std::vector<std::string> sets;
    std::uint64_t decimation = 1;
    std::uint64_t max_points = 0;
    bool print_options = false;
  };
  auto args = std::make_shared<Args>();
  sub->add_option("flight", args->manifest,
                  "flight manifest (flight.yaml, or the folder holding it)")
      ->required();
  sub->add_option("--out", args->out, "calibration file to write (calibration.yaml)")->required();
  sub->add_option("--report", args->report, "JSON report to write (everything a plot needs)");
  sub->add_option("--options", args->options_file, "YAML file with pipeline options");
  sub->add_option("--set", args->sets,
                  "override one option, key=value (e.g. planes.distance_threshold_m=0.05, "
                  "solver.fixed.z_m=true); see `boresight options` for all keys");
  sub->add_option("--decimation", args->decimation, "keep every n-th LiDAR point while loading");
  sub->add_option("--max-points", args->max_points,
                  "LiDAR point budget while loading (0 = all); a budget loads the whole flight "
                  "in memory instead of streaming it");
  sub->add_flag("--print-options", args->print_options,
                "print the effective options as YAML, each with its description, unit and default "
                "(readable again with --options), and exit");
  sub->callback([args, exit_code] {
    PipelineOptions options;
    if (!args->options_file.empty()) {
      options = PipelineOptionsFromYaml(ReadWholeFile(args->options_file), args->options_file);
    }
    std::vector<std::pair<std::string, std::string>> overrides;
    for (const std::string& kv : args->sets) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) {
        throw Error("--set expects key=value, got '" + kv + "'");
      }
      overrides.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    }
    SetPipelineOverrides(&options, overrides);
    try {
      options.Check();
    } catch (const Error& e) {
      // Name where the options came from.
      std::string from = args->options_file;
      if (!args->sets.empty()) from += std::string(from.empty() ? "" : " and ") + "--set";
      if (from.empty()) throw;
      throw Error(from + ": " + e.what());
    }
    if (args->print_options) {
      std::cout << PipelineOptionsToYaml(options, /*with_descriptions=*/true);
      *exit_code = 0;
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    InstallInterruptHandlers();
    ConsoleObserver observer;
    // Interrupted: nothing is written and the previous outputs stay as they were.
    auto interrupted = [&] {
      const std::string outputs =
          args->report.empty() ? args->out + " is" : args->out + " and " + args->report + " are";
      std::fprintf(stderr,
                   "boresight calibrate: stopped by %s (at: %s); nothing was written, %s left "
                   "as it was.\n",
                   SignalName(InterruptSignal()), observer.stage().c_str(), outputs.c_str());
      *exit_code = 128 + InterruptSignal();
    };
    std::fprintf(stderr, "boresight calibrate: loading %s\n", args->manifest.c_str());
    LoadFlightOptions load;
    load.decimation = args->decimation;
    load.max_points = args->max_points;
    load.Check();
    CalibrationResult result;
    try {
      if (load.max_points == 0) {
        // Streaming: the LiDAR points are read once and only the lines' voxels are kept.
        result = CalibrateFlightFile(args->manifest, options, load, {}, &observer);
      } else {
        // A point budget needs the whole flight in memory.
        const Flight flight = LoadFlight(args->manifest, load, &observer);
        std::fprintf(stderr, "  %zu points, %zu trajectory records\n", flight.points.size(),
                     flight.trajectory.size());
        result = RunCalibration(flight, options, {}, &observer);
      }
    } catch (const Cancelled&) {
      interrupted();
      return;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!result.usable) {
      std::cerr << "boresight calibrate: no calibration: " << result.message << "\n"
                << "nothing was written.\n";
      *exit_code = 4;
      return;
    }
    // Both files are written beside their targets first and replace them together.
    StagedOutputs outputs;
    outputs.Stage(args->out, CalibrationToYaml(result));
    if (!args->report.empty()) outputs.Stage(args->report, CalibrationReportJson(result));
    if (InterruptSignal() != 0) {
      interrupted();
      return;  // `outputs` removes its temporary files
    }
    outputs.Commit();
    std::cout << result.BriefReport();
    std::cout << "stage times:";
    for (const StageTiming& t : result.timings)
      std::printf(" %s %.1f s;", t.stage.c_str(), t.seconds);
    std::printf(" total %.1f s\n", seconds);
    // The stages reset the kernel's peak (VmHWM) as they start, so the run's peak is the
    // largest stage peak.
    std::uint64_t run_peak = 0;
    std::printf("peak memory:");
    for (const StageTiming& t : result.timings) {
      if (t.peak_rss_bytes == 0) continue;
      std::printf(" %s %.0f MiB;", t.stage.c_str(), t.peak_rss_bytes / 1048576.0);
      run_peak = std::max(run_peak, t.peak_rss_bytes);
    }
    std::printf(" run %.0f MiB\n", run_peak / 1048576.0);
    const LineCloudSummary& clouds = result.line_clouds;
    std::printf("line clouds: %llu of %llu points kept, %.0f MiB",
                static_cast<unsigned long long>(clouds.kept_points),
                static_cast<unsigned long long>(clouds.raw_points), clouds.bytes / 1048576.0);
    if (clouds.build_peak_bytes > 0) {
      std::printf("; %.0f MiB at most while reading", clouds.build_peak_bytes / 1048576.0);
    }
    std::printf("\n");
    if (clouds.late_points > 0) {
      std::fprintf(stderr,
                   "boresight calibrate: warning: %llu LiDAR points came more than %.0f s out of "
                   "time order, after their line was finished, and were not used\n",
                   static_cast<unsigned long long>(clouds.late_points), kStreamLineFinishLagS);
    }
    std::cout << "wrote " << args->out << (args->report.empty() ? "" : " and " + args->report)
              << "\n";
    *exit_code = 0;
  });
}

}  // namespace boresight::cli

// Accuracy sweep: simulate -> load -> calibrate for scenarios x seeds, against the known truth.
//
//   boresight_accuracy_sweep [--scenarios demo,thesis] [--seeds 1-3] [--scale F]
//                            [--initial-offset-deg 0] [--initial-offset-m 0]
//                            [--set key=value ...] [--sim-set key=value ...]
//                            [--max-points N] [--work-dir DIR] [--keep] [--jobs 1]
//                            [--out results.md]
//
// For each scenario and seed, the flight is simulated into a scratch folder (seed = the noise
// stream; the scene stays the scenario's), loaded with LoadFlight and calibrated with
// RunCalibration from the scenario's initial guess, moved by +-initial-offset-deg on each angle
// and +-initial-offset-m on each lever-arm component (signs drawn from the seed, so a run is
// reproducible). It prints a markdown section per run (error, reported 1 sigma, error/sigma and
// the determined verdict per parameter; wall time per stage; peak RSS) and a summary table.
// Each run happens in its own child process (--jobs of them at a time): its peak RSS is its
// own, and a run that crashes is reported as such without ending the sweep.

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/flight/flight.h"
#include "core/geometry/pose.h"
#include "core/pipeline/pipeline.h"
#include "core/sim/simulator.h"
#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace boresight {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct SweepOptions {
  std::vector<std::string> scenarios = {"thesis", "thesis-two-heights", "recommended", "demo"};
  std::vector<std::uint64_t> seeds = {1};
  double scale = 0.0;                        // simulation scale (line lengths); 0: the scenario's
  double initial_offset_deg = 0.0;           // each initial angle moved by +- this, deg
  double initial_offset_m = 0.0;             // each initial lever-arm component moved by +- this, m
  std::vector<std::string> pipeline_sets;    // key=value pipeline options
  std::vector<std::string> simulation_sets;  // key=value simulation knobs
  std::string pipeline_options_file;         // YAML pipeline options, applied before --set
  std::uint64_t max_points = 0;              // LoadFlight point budget; 0 = all
  std::string work_dir;                      // scratch folder; empty = a new temporary one
  bool keep = false;                         // keep the simulated flights
  std::string out;                           // markdown file to write; empty = stdout only
  int jobs = 1;                              // runs at the same time (child processes)
};

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: KiB
}

std::string Fixed(double value, int decimals) {
  if (!std::isfinite(value)) return value > 0 ? "inf" : (value < 0 ? "-inf" : "nan");
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  return text;
}

std::pair<std::string, std::string> SplitKeyValue(const std::string& kv, const char* flag) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Error(std::string(flag) + " expects key=value, got '" + kv + "'");
  }
  return {kv.substr(0, eq), kv.substr(eq + 1)};
}

PipelineOptions MakePipelineOptions(const SweepOptions& sweep) {
  PipelineOptions options;
  if (!sweep.pipeline_options_file.empty()) {
    options = PipelineOptionsFromYaml(ReadWholeFile(sweep.pipeline_options_file),
                                      sweep.pipeline_options_file);
  }
  std::vector<std::pair<std::string, std::string>> overrides;
  for (const std::string& kv : sweep.pipeline_sets) {
    const auto [key, value] = SplitKeyValue(kv, "--set");
    overrides.emplace_back(key, value);
  }
  SetPipelineOverrides(&options, overrides);
  options.Check();
  return options;
}

SimulationOptions MakeSimulationOptions(const SweepOptions& sweep, const std::string& scenario,
                                        std::uint64_t seed) {
  SimulationOptions options = ScenarioOptions(scenario);
  options.seed = seed;
  if (sweep.scale > 0.0) options.scale = sweep.scale;
  for (const std::string& kv : sweep.simulation_sets) {
    const auto [key, value] = SplitKeyValue(kv, "--sim-set");
    SetSimulationKnob(key, value, &options);
  }
  options.Check();
  return options;
}

// The initial guess moved by +-offset per parameter, signs from the seed.
Extrinsics PerturbedInitial(const Extrinsics& initial, const SweepOptions& sweep,
                            std::uint64_t seed) {
  // seed_seq mixes the seed: nearby seeds give unrelated signs.
  std::seed_seq mixed{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                      0x5eedu};
  std::mt19937_64 rng(mixed);
  Extrinsics e = initial;
  for (int i = 0; i < 6; ++i) {
    const double sign = (rng() >> 63) != 0 ? 1.0 : -1.0;
    e[i] += sign * (i < 3 ? sweep.initial_offset_deg : sweep.initial_offset_m);
  }
  return e;
}

// Stage changes and round summaries to stderr.
class ProgressPrinter : public CalibrationObserver {
 public:
  explicit ProgressPrinter(std::string run) : run_(std::move(run)) {}
  void Update(const std::string& stage, double fraction) override {
    if (stage == last_stage_) return;
    last_stage_ = stage;
    std::fprintf(stderr, "[%s] %s\n", run_.c_str(), stage.c_str());
  }
  void OnOuterIteration(const OuterIteration& it) override {
    std::fprintf(stderr,
                 "[%s] round %d: %zu planes, %zu groups, %zu points, rms %.1f mm; "
                 "%.4f %.4f %.4f deg, %.4f %.4f %.4f m\n",
                 run_.c_str(), it.index + 1, it.planes_detected, it.groups, it.points_used,
                 it.residuals.rms_m * 1000.0, it.estimate.roll_deg, it.estimate.pitch_deg,
                 it.estimate.yaw_deg, it.estimate.x_m, it.estimate.y_m, it.estimate.z_m);
  }

 private:
  std::string run_;
  std::string last_stage_;
};

// One run's outcome: its markdown section and its row of the summary table.
struct RunReport {
  std::string section;
  std::string summary_row;
};

RunReport RunOne(const SweepOptions& sweep, const std::string& scenario, std::uint64_t seed,
                 const fs::path& scratch) {
  const std::string run = scenario + " seed " + std::to_string(seed);
  const auto run_start = Clock::now();
  std::vector<std::pair<std::string, double>> stages;  // name, wall s

  // Simulate.
  const SimulationOptions sim_options = MakeSimulationOptions(sweep, scenario, seed);
  const PipelineOptions pipeline_options = MakePipelineOptions(sweep);
  std::fprintf(stderr, "[%s] simulating into %s\n", run.c_str(), scratch.string().c_str());
  auto t = Clock::now();
  const SimulationSummary sim = SimulateFlight(sim_options, scratch.string());
  stages.emplace_back("simulate", Seconds(t));
  const double rss_after_simulate = PeakRssMiB();
  const SimulationTruth truth = ReadSimulationTruth(sim.truth_path);

  // Load.
  std::fprintf(stderr, "[%s] loading %llu points\n", run.c_str(),
               static_cast<unsigned long long>(sim.points));
  LoadFlightOptions load;
  load.max_points = sweep.max_points;
  t = Clock::now();
  Flight flight = LoadFlight(sim.manifest_path, load);
  stages.emplace_back("load", Seconds(t));
  const double rss_after_load = PeakRssMiB();
  const Extrinsics initial = PerturbedInitial(truth.initial_body_from_lidar, sweep, seed);
  flight.manifest.initial_body_from_lidar = initial;

  // Calibrate.
  ProgressPrinter printer(run);
  t = Clock::now();
  const CalibrationResult result = RunCalibration(flight, pipeline_options, {}, &printer);
  const double calibrate_s = Seconds(t);
  const double rss_after_calibrate = PeakRssMiB();
  const double total_s = Seconds(run_start);

  const Extrinsics& truth_e = truth.body_from_lidar;
  const Extrinsics& estimate = result.estimate;
  std::ostringstream md;
  md << "### " << scenario << ", seed " << seed << " (scale " << sim_options.scale << ")\n\n";
  md << "- simulated: " << Fixed(sim.flight_duration_s, 1) << " s of flight, " << sim.points
     << " returns, " << sim.scene_triangles << " scene triangles\n";
  md << "- INS attitude error, mean over the flight (turns the LiDAR as a boresight error does): "
        "roll "
     << Fixed(sim.mean_ins_roll_error_deg, 4) << ", pitch "
     << Fixed(sim.mean_ins_pitch_error_deg, 4) << ", heading "
     << Fixed(sim.mean_ins_heading_error_deg, 4) << " deg\n";
  md << "- loaded: " << flight.points.size() << " points, " << flight.trajectory.size()
     << " trajectory records\n";
  md << "- calibration: " << (result.usable ? "usable" : "NOT usable") << "; "
     << result.lines.size() << " lines, " << result.history.size() << " outer rounds, "
     << result.solve.group_count << " plane groups, " << result.solve.point_count
     << " solver points, sigma0 " << Fixed(result.solve.sigma0_m * 1000.0, 2) << " mm\n";
  if (!result.message.empty()) {
    std::string message = result.message;
    std::replace(message.begin(), message.end(), '\n', ' ');
    md << "- message: " << message << "\n";
  }
  // The information floor beside each 1 sigma (when computed): how far the processing is
  // from what the flight could give.
  const InformationFloorEstimate& floor = result.information_floor;
  auto floor_cells = [&](int i, double sigma, double unit, int decimals) {
    const double f = floor.computed ? floor.sigma(i) : NAN;
    if (!std::isfinite(f) || !(f > 0)) return std::string(" - | - |");
    return " " + Fixed(f * unit, decimals + 1) + " | " + Fixed(sigma / f, 1) + " |";
  };
  md << "\n| parameter | truth | initial | estimate | error | 1σ | error/σ | determined | floor 1σ "
        "| 1σ/floor |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---|---:|---:|\n";
  double max_angle_error_deg = 0.0, max_lever_error_m = 0.0, max_error_over_sigma = 0.0;
  std::string undetermined;
  double yaw_error_deg = 0.0;
  for (int i = 0; i < 6; ++i) {
    const bool angle = i < 3;
    const double error = angle ? RadToDeg(WrapAngleRad(DegToRad(estimate[i] - truth_e[i])))
                               : estimate[i] - truth_e[i];
    if (i == 2) yaw_error_deg = error;
    const ParameterVerdict& verdict = result.solve.observability.parameters[i];
    const double sigma = verdict.sigma;
    const double ratio = sigma > 0.0 ? std::abs(error) / sigma : INFINITY;
    const bool fixed = pipeline_options.solver.fixed[i];
    if (angle) {
      max_angle_error_deg = std::max(max_angle_error_deg, std::abs(error));
    } else {
      max_lever_error_m = std::max(max_lever_error_m, std::abs(error));
    }
    if (!fixed && std::isfinite(ratio))
      max_error_over_sigma = std::max(max_error_over_sigma, ratio);
    if (!fixed && !verdict.determined) {
      undetermined += (undetermined.empty() ? "" : " ") + std::string(Extrinsics::ParameterName(i));
    }
    const int decimals = angle ? 5 : 4;  // 0.00001 deg, 0.1 mm
    md << "| " << Extrinsics::ParameterName(i) << " | " << Fixed(truth_e[i], decimals) << " | "
       << Fixed(initial[i], decimals) << " | " << Fixed(estimate[i], decimals) << " | "
       << Fixed(error, decimals) << " | " << Fixed(sigma, decimals) << " | "
       << (fixed ? "fixed" : Fixed(ratio, 2)) << " | "
       << (fixed ? "fixed" : (verdict.determined ? "yes" : "no")) << " |"
       << floor_cells(i, sigma, 1.0, decimals) << "\n";
  }
  // The LiDAR time offset: truth is what the manifest should have said.
  const double truth_offset_s = -sim_options.clock_offset_s;
  const double offset_error_s = result.lidar_time_offset_s - truth_offset_s;
  double offset_ratio = 0.0;
  {
    const ParameterVerdict& verdict = result.solve.observability.parameters[kTimeOffsetIndex];
    const bool held = !result.solve.time_offset_estimated;
    const double sigma = held ? 0.0 : verdict.sigma;
    offset_ratio = sigma > 0.0 ? std::abs(offset_error_s) / sigma : INFINITY;
    if (!held && std::isfinite(offset_ratio))
      max_error_over_sigma = std::max(max_error_over_sigma, offset_ratio);
    if (!held && !verdict.determined)
      undetermined += (undetermined.empty() ? "" : " ") + std::string("time_offset_s");
    md << "| time_offset_ms | " << Fixed(truth_offset_s * 1000.0, 3) << " | "
       << Fixed(result.initial_lidar_time_offset_s * 1000.0, 3) << " | "
       << Fixed(result.lidar_time_offset_s * 1000.0, 3) << " | "
       << Fixed(offset_error_s * 1000.0, 3) << " | " << Fixed(sigma * 1000.0, 3) << " | "
       << (held ? "held" : Fixed(offset_ratio, 2)) << " | "
       << (held ? "held" : (verdict.determined ? "yes" : "no")) << " |"
       << floor_cells(kTimeOffsetIndex, sigma, 1000.0, 3) << "\n";
  }
  const double rotation_error_deg = RadToDeg(RotationAngleBetween(
      estimate.ToBodyFromLidar().rotation, truth_e.ToBodyFromLidar().rotation));
  const double lever_error_norm_m = std::hypot(
      estimate.x_m - truth_e.x_m, estimate.y_m - truth_e.y_m, estimate.z_m - truth_e.z_m);
  md << "\nRotation error (angle of R_est^T R_true): " << Fixed(rotation_error_deg, 4)
     << " deg; lever-arm error norm: " << Fixed(lever_error_norm_m * 100.0, 2) << " cm.\n";
  // A constant INS heading error turns a level body's points as a boresight yaw does: the yaw
  // error less what the INS's own mean heading error explains (error + mean: est - truth runs
  // opposite to the INS's error).
  const double yaw_beyond_ins_deg = yaw_error_deg + sim.mean_ins_heading_error_deg;
  md << "Yaw error with the INS's mean heading error added: " << Fixed(yaw_beyond_ins_deg, 4)
     << " deg (a constant INS heading error moves the points of level lines exactly as a "
        "boresight yaw does).\n";

  md << "\n| stage | wall s |\n|---|---:|\n";
  for (const auto& [name, seconds] : stages)
    md << "| " << name << " | " << Fixed(seconds, 2) << " |\n";
  for (const StageTiming& st : result.timings) {
    md << "| calibrate: " << st.stage << " | " << Fixed(st.seconds, 2) << " |\n";
  }
  md << "| calibrate (all) | " << Fixed(calibrate_s, 2) << " |\n";
  md << "| total | " << Fixed(total_s, 2) << " |\n";
  md << "\nPeak RSS (MiB): after simulate " << Fixed(rss_after_simulate, 0) << ", after load "
     << Fixed(rss_after_load, 0) << ", after calibrate " << Fixed(rss_after_calibrate, 0)
     << ".\n\n";

  std::ostringstream row;
  row << "| " << scenario << " | " << seed << " | " << (result.usable ? "yes" : "no") << " | "
      << Fixed(rotation_error_deg, 4) << " | " << Fixed(max_angle_error_deg, 4) << " | "
      << Fixed(max_lever_error_m * 100.0, 2) << " | " << Fixed(offset_error_s * 1000.0, 3) << " | "
      << Fixed(max_error_over_sigma, 2) << " | " << Fixed(yaw_error_deg, 4) << " | "
      << Fixed(yaw_beyond_ins_deg, 4) << " | " << (undetermined.empty() ? "-" : undetermined)
      << " | " << Fixed(total_s, 1) << " | " << Fixed(rss_after_calibrate, 0) << " |";
  return {md.str(), row.str()};
}

// One run of the sweep and its child process.
struct Job {
  std::size_t index = 0;  // position in the report
  std::string scenario;
  std::uint64_t seed = 0;
  fs::path scratch;      // the simulated flight
  fs::path report_path;  // where the child leaves its report
};

// Starts RunOne in a child process, which writes "<summary row>\n<section>" to
// job.report_path. Returns the child's pid.
pid_t StartJob(const SweepOptions& sweep, const Job& job) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw Error(std::string("fork: ") + std::strerror(errno));
  if (pid > 0) return pid;
  int code = 0;
  std::string payload;
  try {
    const RunReport report = RunOne(sweep, job.scenario, job.seed, job.scratch);
    payload = report.summary_row + "\n" + report.section;
  } catch (...) {
    std::string what = "unknown exception";
    try {
      throw;
    } catch (const std::exception& e) {
      what = e.what();
    } catch (const Cancelled&) {
      what = "cancelled";
    } catch (...) {
    }
    std::replace(what.begin(), what.end(), '\n', ' ');
    payload = "| " + job.scenario + " | " + std::to_string(job.seed) +
              " | error | | | | | | | | | | |\n### " + job.scenario + ", seed " +
              std::to_string(job.seed) + "\n\nfailed: " + what + "\n\n";
    code = 3;
  }
  try {
    WriteFileAtomically(job.report_path.string(), payload);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boresight_accuracy_sweep: %s\n", e.what());
    code = 4;
  }
  std::fflush(nullptr);
  _exit(code);
}

// The report a finished child left, or a note that it crashed.
RunReport FinishJob(const Job& job, int status) {
  std::string payload;
  std::error_code error;
  if (fs::is_regular_file(job.report_path, error)) {
    payload = ReadWholeFile(job.report_path.string());
    fs::remove(job.report_path, error);
  }
  const auto newline = payload.find('\n');
  if (WIFSIGNALED(status) || newline == std::string::npos) {
    const std::string why = WIFSIGNALED(status)
                                ? "killed by signal " + std::to_string(WTERMSIG(status))
                                : "exited with code " + std::to_string(WEXITSTATUS(status));
    return {"### " + job.scenario + ", seed " + std::to_string(job.seed) + "\n\ncrashed: " + why +
                "\n\n",
            "| " + job.scenario + " | " + std::to_string(job.seed) +
                " | crashed | | | | | | | | | | |"};
  }
  return {payload.substr(newline + 1), payload.substr(0, newline)};
}

std::vector<std::uint64_t> ParseSeeds(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) {
    if (item.empty()) continue;
    const auto dash = item.find('-');
    try {
      std::size_t used = 0;
      if (dash == std::string::npos) {
        seeds.push_back(std::stoull(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } else {
        const std::uint64_t first = std::stoull(item.substr(0, dash));
        const std::uint64_t last = std::stoull(item.substr(dash + 1), &used);
        if (used != item.size() - dash - 1 || last < first || last - first > 1000) {
          throw std::invalid_argument(item);
        }
        for (std::uint64_t s = first; s <= last; ++s) seeds.push_back(s);
      }
    } catch (const std::logic_error&) {
      throw Error("--seeds: '" + item + "' is not a seed or a range like 1-3");
    }
  }
  if (seeds.empty()) throw Error("--seeds: no seed given");
  return seeds;
}

std::vector<std::string> ParseScenarios(const std::string& text) {
  std::vector<std::string> names;
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) {
    if (item.empty()) continue;
    ScenarioOptions(item);  // throws Error listing the known names
    names.push_back(item);
  }
  if (names.empty()) throw Error("--scenarios: no scenario given");
  return names;
}

int Main(int argc, char** argv) {
  SweepOptions sweep;
  std::string scenarios_text = "thesis,thesis-two-heights,recommended,demo";
  std::string seeds_text = "1";
  CLI::App app{"Accuracy of the calibration on simulated flights with known truth"};
  app.add_option("--scenarios", scenarios_text, "comma-separated scenario names")
      ->capture_default_str();
  app.add_option("--seeds", seeds_text, "noise seeds: list and ranges, e.g. 1-3,7")
      ->capture_default_str();
  app.add_option("--scale", sweep.scale,
                 "simulation scale (line lengths), (0, 20]; 0: each scenario's own (1 but for "
                 "survey-10min)")
      ->capture_default_str();
  app.add_option("--initial-offset-deg", sweep.initial_offset_deg,
                 "move each initial angle by +- this (sign from the seed), deg")
      ->capture_default_str();
  app.add_option("--initial-offset-m", sweep.initial_offset_m,
                 "move each initial lever-arm component by +- this (sign from the seed), m")
      ->capture_default_str();
  app.add_option("--options", sweep.pipeline_options_file, "YAML file with pipeline options");
  app.add_option("--set", sweep.pipeline_sets, "pipeline option key=value (repeatable)");
  app.add_option("--sim-set", sweep.simulation_sets, "simulation knob key=value (repeatable)");
  app.add_option("--max-points", sweep.max_points, "LiDAR point budget while loading (0 = all)");
  app.add_option("--work-dir", sweep.work_dir, "scratch folder (default: a new temporary one)");
  app.add_flag("--keep", sweep.keep, "keep the simulated flights in the scratch folder");
  app.add_option("--jobs", sweep.jobs, "runs at the same time, each its own process")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  app.add_option("--out", sweep.out, "also write the markdown report to this file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    sweep.scenarios = ParseScenarios(scenarios_text);
    sweep.seeds = ParseSeeds(seeds_text);
    if (!(sweep.initial_offset_deg >= 0.0) || !(sweep.initial_offset_m >= 0.0)) {
      throw Error("--initial-offset-deg and --initial-offset-m must be >= 0");
    }
    if (!(sweep.scale >= 0.0)) throw Error("--scale must be > 0 (or 0: each scenario's own)");
    MakePipelineOptions(sweep);  // bad options fail before any simulation
    for (const std::string& s : sweep.scenarios) MakeSimulationOptions(sweep, s, 1);

    const bool temporary = sweep.work_dir.empty();
    const fs::path work =
        temporary ? fs::temp_directory_path() / ("boresight-sweep-" + std::to_string(getpid()))
                  : fs::absolute(sweep.work_dir);
    fs::create_directories(work);

    std::ostringstream header;
    header << "# Accuracy sweep\n\n"
           << "Scenarios " << scenarios_text << "; seeds " << seeds_text << "; scale ";
    if (sweep.scale > 0.0) {
      header << sweep.scale;
    } else {
      header << "the scenario's";
    }
    header << "; initial offset +-" << sweep.initial_offset_deg << " deg, +-"
           << sweep.initial_offset_m << " m";
    for (const std::string& kv : sweep.pipeline_sets) header << "; --set " << kv;
    for (const std::string& kv : sweep.simulation_sets) header << "; --sim-set " << kv;
    header << ".\nError = estimate - truth; 1σ and the determined verdict are the solver's own; "
              "error/σ is |error| / 1σ.\n\n";

    std::vector<Job> queue;
    for (const std::string& scenario : sweep.scenarios) {
      for (const std::uint64_t seed : sweep.seeds) {
        Job job;
        job.index = queue.size();
        job.scenario = scenario;
        job.seed = seed;
        job.scratch = work / (scenario + "-seed" + std::to_string(seed));
        job.report_path = work / (scenario + "-seed" + std::to_string(seed) + ".report.md");
        queue.push_back(job);
      }
    }
    std::vector<RunReport> reports(queue.size());
    std::map<pid_t, Job> running;
    std::size_t next = 0;
    while (next < queue.size() || !running.empty()) {
      while (next < queue.size() && static_cast<int>(running.size()) < sweep.jobs) {
        running[StartJob(sweep, queue[next])] = queue[next];
        ++next;
      }
      int status = 0;
      const pid_t pid = waitpid(-1, &status, 0);
      if (pid < 0) throw Error(std::string("waitpid: ") + std::strerror(errno));
      const auto done = running.find(pid);
      if (done == running.end()) continue;
      const Job job = done->second;
      running.erase(done);
      reports[job.index] = FinishJob(job, status);
      if (!sweep.keep) {
        std::error_code ignored;
        fs::remove_all(job.scratch, ignored);
      }
      std::cout << reports[job.index].section << std::flush;
    }
    if (temporary && !sweep.keep) {
      std::error_code ignored;
      fs::remove(work, ignored);
    }

    std::ostringstream summary;
    summary << "## Summary\n\n"
            << "| scenario | seed | usable | rotation error deg | max angle error deg | max lever "
               "error cm | time offset error ms | max error/σ | yaw error deg | yaw error + INS "
               "mean heading error deg | not determined | wall s | peak RSS MiB |\n"
            << "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|\n";
    for (const RunReport& r : reports) summary << r.summary_row << "\n";
    summary << "\n";
    std::cout << summary.str() << std::flush;
    if (!sweep.out.empty()) {
      std::string all = header.str() + summary.str() + "## Runs\n\n";
      for (const RunReport& r : reports) all += r.section;
      WriteFileAtomically(sweep.out, all);
    }
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "boresight_accuracy_sweep: %s\n", e.what());
    return 1;
  }
}

}  // namespace
}  // namespace boresight

int main(int argc, char** argv) { return boresight::Main(argc, argv); }

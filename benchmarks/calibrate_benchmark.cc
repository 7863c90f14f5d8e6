// boresight_bench_calibrate: whole calibrations (CalibrateFlightFile, as `boresight calibrate`
// runs it) of one flight under several option sets in the same process, in turn (A B C A B C
// ...), so that every set sees the same machine load. Prints per set the median wall time
// (min-max), CPU time, peak resident memory and the stage times, the ratio of each set's
// median wall time to the first's, and whether its calibration is the same bits as the
// first's (it must be for sets that change only thread counts).
//
//   boresight_bench_calibrate (FLIGHT.yaml | --scenario NAME [--seed N] [--scale S])
//       [--runs 3] [--config NAME:key=value,key=value ...] [--out results.md]
//
// Without --config: `today` (the defaults), `one_thread` (line_cloud.threads=1,
// planes.threads=1, solver.num_threads=1) and `baseline` (one thread, and the solver's, the first
// round's and the later rounds' shortcuts off, a residual block per point: the engine before this
// round's speed work, as far as options reach; the line clouds' storage changed with no option).

#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/flight/flight.h"
#include "core/pipeline/pipeline.h"
#include "core/sim/simulator.h"
#include "core/util/error.h"

namespace boresight {
namespace {

struct Config {
  std::string name;
  std::vector<std::pair<std::string, std::string>> sets;  // option key, value
  PipelineOptions options;
};

struct Run {
  double wall_s = 0.0, cpu_s = 0.0;
  double peak_mib = 0.0;
  std::map<std::string, double> stage_s;
  CalibrationResult result;
};

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return t.tv_sec + t.tv_usec * 1e-6; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// "name:key=value,key=value"
Config ParseConfig(const std::string& text) {
  Config c;
  const std::size_t colon = text.find(':');
  c.name = text.substr(0, colon);
  Require(!c.name.empty(), "--config '" + text + "': needs a name before ':'");
  if (colon != std::string::npos) {
    std::stringstream list(text.substr(colon + 1));
    std::string kv;
    while (std::getline(list, kv, ',')) {
      if (kv.empty()) continue;
      const std::size_t eq = kv.find('=');
      Require(eq != std::string::npos && eq > 0,
              "--config '" + text + "': expected key=value, got '" + kv + "'");
      c.sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    }
  }
  SetPipelineOverrides(&c.options, c.sets);
  c.options.Check();
  return c;
}

std::vector<Config> DefaultConfigs() {
  const std::string threads = "line_cloud.threads=1,planes.threads=1,solver.num_threads=1";
  return {ParseConfig("today"), ParseConfig("one_thread:" + threads),
          ParseConfig("baseline:" + threads +
                      ",solver.extrinsics_step_tolerance_deg=0,solver.extrinsics_step_tolerance_m=0"
                      ",solver.extrinsics_step_tolerance_s=0"
                      ",sampling.first_round_max_points_per_plane=0,refit_max_rms_growth_m=0"
                      ",solver.points_per_residual_block=1")};
}

bool SameBits(const CalibrationResult& a, const CalibrationResult& b) {
  if (a.usable != b.usable || a.lidar_time_offset_s != b.lidar_time_offset_s) return false;
  const auto sa = a.solve.Sigma(), sb = b.solve.Sigma();
  for (int i = 0; i < 6; ++i) {
    if (a.estimate[i] != b.estimate[i]) return false;
  }
  for (std::size_t i = 0; i < sa.size(); ++i) {
    if (sa[i] != sb[i]) return false;
  }
  return true;
}

std::string Fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

std::string Report(const std::string& flight, const std::vector<Config>& configs,
                   const std::vector<std::vector<Run>>& runs) {
  std::ostringstream s;
  s << "## boresight_bench_calibrate: " << flight << "\n\n"
    << runs.front().size() << " runs per set, in turn; medians (min-max).\n\n";
  std::vector<std::string> stages;  // in the order of the first run
  for (const StageTiming& t : runs.front().front().result.timings) stages.push_back(t.stage);
  s << "| set | wall s | CPU s | peak MiB | ratio to " << configs.front().name << " | same bits as "
    << configs.front().name << " |";
  for (const std::string& st : stages) s << " " << st << " s |";
  s << "\n|---|---:|---:|---:|---:|---|";
  for (std::size_t k = 0; k < stages.size(); ++k) s << "---:|";
  s << "\n";
  const double first_wall = [&] {
    std::vector<double> w;
    for (const Run& r : runs.front()) w.push_back(r.wall_s);
    return Median(w);
  }();
  for (std::size_t c = 0; c < configs.size(); ++c) {
    std::vector<double> wall, cpu, peak;
    bool same = true;
    for (std::size_t r = 0; r < runs[c].size(); ++r) {
      wall.push_back(runs[c][r].wall_s);
      cpu.push_back(runs[c][r].cpu_s);
      peak.push_back(runs[c][r].peak_mib);
      same = same && SameBits(runs[c][r].result, runs.front().front().result);
    }
    s << "| " << configs[c].name << " | " << Fixed(Median(wall), 1) << " ("
      << Fixed(*std::min_element(wall.begin(), wall.end()), 1) << "-"
      << Fixed(*std::max_element(wall.begin(), wall.end()), 1) << ") | " << Fixed(Median(cpu), 1)
      << " | " << Fixed(Median(peak), 0) << " | " << Fixed(Median(wall) / first_wall, 2) << " | "
      << (same ? "yes" : "no") << " |";
    for (const std::string& st : stages) {
      std::vector<double> v;
      for (const Run& r : runs[c]) {
        const auto it = r.stage_s.find(st);
        if (it != r.stage_s.end()) v.push_back(it->second);
      }
      s << " " << (v.empty() ? std::string("-") : Fixed(Median(v), 2)) << " |";
    }
    s << "\n";
  }
  s << "\nSets:\n";
  for (const Config& c : configs) {
    s << "- `" << c.name << "`:";
    if (c.sets.empty()) s << " the defaults";
    for (const auto& [key, value] : c.sets) s << " `" << key << "=" << value << "`";
    s << "\n";
  }
  const Run& first = runs.front().front();
  s << "\nThe first set's calibration: " << (first.result.usable ? "usable" : "not usable")
    << "; roll " << Fixed(first.result.estimate.roll_deg, 5) << " pitch "
    << Fixed(first.result.estimate.pitch_deg, 5) << " yaw "
    << Fixed(first.result.estimate.yaw_deg, 5) << " deg, lever "
    << Fixed(first.result.estimate.x_m, 4) << " " << Fixed(first.result.estimate.y_m, 4) << " "
    << Fixed(first.result.estimate.z_m, 4) << " m, time offset "
    << Fixed(first.result.lidar_time_offset_s * 1000, 3) << " ms.\n";
  return s.str();
}

int Main(int argc, char** argv) {
  CLI::App app{"Whole calibrations of one flight under several option sets, in turn"};
  std::string manifest, scenario, out_path, work_dir;
  std::uint64_t seed = 1;
  double scale = 1.0;
  int runs_per_config = 3;
  std::vector<std::string> config_texts;
  app.add_option("flight", manifest, "flight manifest (flight.yaml)");
  app.add_option("--scenario", scenario, "simulate this scenario first (demo, recommended, ...)");
  app.add_option("--seed", seed, "simulation seed")->capture_default_str();
  app.add_option("--scale", scale, "simulation scale")->capture_default_str();
  app.add_option("--work-dir", work_dir,
                 "where --scenario writes its flight (default: a temp dir)");
  app.add_option("--runs", runs_per_config, "runs per option set")->capture_default_str();
  app.add_option("--config", config_texts, "NAME:key=value,key=value (repeatable)");
  app.add_option("--out", out_path, "also write the markdown report here");
  CLI11_PARSE(app, argc, argv);
  try {
    Require(runs_per_config >= 1, "--runs must be >= 1");
    Require(manifest.empty() != scenario.empty(), "give a flight manifest or --scenario, not both");
    if (!scenario.empty()) {
      SimulationOptions sim = ScenarioOptions(scenario);
      sim.seed = seed;
      sim.scale = scale;
      sim.Check();
      if (work_dir.empty()) {
        work_dir = (std::filesystem::temp_directory_path() /
                    ("boresight-bench-" + scenario + "-" + std::to_string(seed)))
                       .string();
      }
      std::fprintf(stderr, "simulating %s seed %llu into %s\n", scenario.c_str(),
                   static_cast<unsigned long long>(seed), work_dir.c_str());
      manifest = SimulateFlight(sim, work_dir).manifest_path;
    }
    std::vector<Config> configs;
    for (const std::string& t : config_texts) configs.push_back(ParseConfig(t));
    if (configs.empty()) configs = DefaultConfigs();
    std::vector<std::vector<Run>> runs(configs.size());
    for (int r = 0; r < runs_per_config; ++r) {
      for (std::size_t c = 0; c < configs.size(); ++c) {
        std::fprintf(stderr, "run %d of %d: %s\n", r + 1, runs_per_config, configs[c].name.c_str());
        ResetPeakRss();
        const double cpu0 = CpuSeconds();
        const auto t0 = std::chrono::steady_clock::now();
        Run run;
        run.result = CalibrateFlightFile(manifest, configs[c].options, LoadFlightOptions{});
        run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        run.cpu_s = CpuSeconds() - cpu0;
        run.peak_mib = static_cast<double>(PeakRssBytes()) / (1024.0 * 1024.0);
        for (const StageTiming& t : run.result.timings) run.stage_s[t.stage] = t.seconds;
        std::fprintf(stderr, "  %.1f s, %.0f MiB, %s\n", run.wall_s, run.peak_mib,
                     run.result.usable ? "usable" : run.result.message.c_str());
        run.result.solve.iterations.clear();  // keep what the report reads
        runs[c].push_back(std::move(run));
      }
    }
    const std::string report = Report(manifest, configs, runs);
    std::cout << report;
    if (!out_path.empty()) {
      std::ofstream out(out_path);
      out << report;
      Require(static_cast<bool>(out), "could not write " + out_path);
    }
    return 0;
  } catch (const Error& e) {
    std::cerr << "boresight_bench_calibrate: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace
}  // namespace boresight

int main(int argc, char** argv) { return boresight::Main(argc, argv); }

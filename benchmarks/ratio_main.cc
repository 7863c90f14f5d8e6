#include "benchmarks/ratio_main.h"

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "core/util/error.h"

namespace boresight::bench {
namespace {

// Forwards everything to the reporter --benchmark_format asks for and keeps the counters of
// every iteration run.
class RatioReporter : public benchmark::BenchmarkReporter {
 public:
  explicit RatioReporter(benchmark::BenchmarkReporter* display) : display_(display) {}

  bool ReportContext(const Context& context) override { return display_->ReportContext(context); }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      if (run.run_type != Run::RT_Iteration && !median) continue;
      std::string key = run.run_name.function_name;
      if (!run.run_name.args.empty()) key += "/" + run.run_name.args;
      for (const auto& [counter_name, counter] : run.counters) {
        (median ? medians_ : values_)[key][counter_name].push_back(counter.value);
      }
    }
    display_->ReportRuns(runs);
  }
  void Finalize() override { display_->Finalize(); }

  // Median of a counter over the repetitions (Google Benchmark's own median aggregate when
  // it reported one); false when the benchmark did not run.
  bool Median(const std::string& name, const std::string& counter, double* value) const {
    return MedianOf(medians_, name, counter, value) || MedianOf(values_, name, counter, value);
  }

 private:
  using Values = std::map<std::string, std::map<std::string, std::vector<double>>>;
  static bool MedianOf(const Values& values, const std::string& name, const std::string& counter,
                       double* value) {
    const auto by_name = values.find(name);
    if (by_name == values.end()) return false;
    const auto by_counter = by_name->second.find(counter);
    if (by_counter == by_name->second.end() || by_counter->second.empty()) return false;
    std::vector<double> v = by_counter->second;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    *value = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    return true;
  }

  benchmark::BenchmarkReporter* display_;  // owned by Google Benchmark
  Values values_;                          // per benchmark, counter: iteration runs
  Values medians_;                         // ... the median aggregates
};

}  // namespace

int RunWithRatios(int argc, char** argv,
                  const std::function<std::vector<Ratio>()>& register_benchmarks,
                  const std::function<bool(int, char**)>& parse_own_args) try {
  benchmark::Initialize(&argc, argv);
  if (parse_own_args ? !parse_own_args(argc, argv)
                     : benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 2;
  }
  const std::vector<Ratio> ratios = register_benchmarks();
  RatioReporter reporter(benchmark::CreateDefaultDisplayReporter());
  benchmark::RunSpecifiedBenchmarks(&reporter);
  if (!ratios.empty()) {
    std::printf("\nRatios (same process, medians over repetitions):\n");
    int skipped = 0;
    for (const Ratio& r : ratios) {
      double value = 0.0, base = 0.0;
      if (!reporter.Median(r.name, r.counter, &value) ||
          !reporter.Median(r.baseline, r.counter, &base) || base <= 0.0) {
        ++skipped;
        continue;
      }
      std::printf("  %s vs %s: %s ratio %.4g  (%s)\n", r.name.c_str(), r.baseline.c_str(),
                  r.counter.c_str(), value / base, r.meaning.c_str());
    }
    if (skipped > 0) std::printf("  (%d skipped: a benchmark of the pair did not run)\n", skipped);
  }
  std::printf("Peak RSS: %.1f MiB\n", PeakRssMiB());
  benchmark::Shutdown();
  return 0;
} catch (const Error& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}

void ReadFileBytes(benchmark::State& state, const std::string& path) {
  std::vector<char> buffer(1 << 20);
  std::uint64_t total = 0;
  for (auto _ : state) {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (file == nullptr) {
      state.SkipWithError(("cannot open " + path).c_str());
      return;
    }
    std::size_t got = 0;
    while ((got = std::fread(buffer.data(), 1, buffer.size(), file)) > 0) {
      total += got;
      benchmark::DoNotOptimize(buffer.data());
    }
    std::fclose(file);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(total));
}

double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: KiB
}

}  // namespace boresight::bench

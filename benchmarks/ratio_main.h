#pragma once
// A main() for Google Benchmark programs that also prints speed ratios against a baseline
// measured in the same process: after the usual console table, one line per comparison
//   <name> vs <baseline>: <counter> ratio <x>  (<meaning>)
// Ratios are medians over --benchmark_repetitions; comparisons whose benchmarks were
// filtered out (or failed) are only counted as skipped. Every Google Benchmark flag works as usual
// (--benchmark_filter, --benchmark_repetitions, --benchmark_out=file.json, ...).

#include <benchmark/benchmark.h>

#include <functional>
#include <string>
#include <vector>

namespace boresight::bench {

// Compares `counter` (a rate, e.g. "items_per_second" or "bytes_per_second") of benchmark
// `name` with the same counter of `baseline`. Names are the family name plus "/<args>"
// without the "/real_time" or "/min_time" suffixes.
struct Ratio {
  std::string name;
  std::string baseline;
  std::string counter = "items_per_second";
  std::string meaning;  // one phrase printed next to the ratio
};

// Initializes Google Benchmark (which removes its own flags from argv), then calls
// `parse_own_args(argc, argv)` for the program's remaining flags (it returns false to stop
// with exit code 2; without it, unknown flags are an error), then `register_benchmarks()`,
// which registers the benchmarks and returns the comparisons to print; runs them and prints
// the ratios. Returns the process exit code (1 after printing a boresight::Error).
int RunWithRatios(int argc, char** argv,
                  const std::function<std::vector<Ratio>()>& register_benchmarks,
                  const std::function<bool(int, char**)>& parse_own_args = nullptr);

// Process peak resident set size (getrusage), MiB.
double PeakRssMiB();

// A baseline benchmark body: reads the file at `path` whole with fread, 1 MiB at a time
// (page cache warm after the first pass), bytes_per_second set.
void ReadFileBytes(benchmark::State& state, const std::string& path);

}  // namespace boresight::bench

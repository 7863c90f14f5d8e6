// Pose interpolation speed: Trajectory::Cursor (remembers the last interval) against
// Trajectory::LocalFromBodyAt (bucket index + short search) on the same times, in the same
// process. The trajectory: 10 min at 1 kHz, heading swinging through +-179 deg (slerp across
// the wrap). Times: sequential at the VLP-16 point rate (300 000 /s, about 300 queries per
// record interval) or uniformly random over the whole span.
//
//   boresight_bench_nav [Google Benchmark flags]

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "benchmarks/ratio_main.h"
#include "core/nav/trajectory.h"

namespace boresight {
namespace {

constexpr double kRecordRateHz = 1000.0;
constexpr int kRecords = 600000;
constexpr double kPointRateHz = 300000.0;
constexpr int kRandomTimes = 1 << 20;

const Trajectory& BenchTrajectory() {
  static const Trajectory trajectory = [] {
    const Geodetic origin{DegToRad(41.18), DegToRad(-8.6), 150.0};
    std::vector<NavRecord> records(kRecords);
    for (int i = 0; i < kRecords; ++i) {
      const double t = i / kRecordRateHz;
      NavRecord& r = records[i];
      r.time_gps_sow = 1000.0 + t;
      r.position = origin;
      r.position.latitude_rad += 10.0 * t / 6.37e6;  // 10 m/s north
      r.roll_rad = DegToRad(2.0 * std::sin(t));
      r.pitch_rad = DegToRad(3.0 * std::cos(0.5 * t));
      r.heading_rad = DegToRad(179.0 * std::sin(0.01 * t));
    }
    return Trajectory(std::move(records), "bench.out");
  }();
  return trajectory;
}

const std::vector<double>& RandomTimes() {
  static const std::vector<double> times = [] {
    const Trajectory& trajectory = BenchTrajectory();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> when(trajectory.start_time(), trajectory.end_time());
    std::vector<double> t(kRandomTimes);
    for (double& x : t) x = when(rng);
    return t;
  }();
  return times;
}

// Sequential times: start + i / kPointRateHz, wrapping to the start at the end of the span.
class SequentialTimes {
 public:
  explicit SequentialTimes(const Trajectory& trajectory)
      : start_(trajectory.start_time()),
        count_(static_cast<std::int64_t>(trajectory.duration_s() * kPointRateHz)) {}
  double Next() {
    if (i_ >= count_) i_ = 0;
    return start_ + static_cast<double>(i_++) / kPointRateHz;
  }

 private:
  double start_;
  std::int64_t count_;
  std::int64_t i_ = 0;
};

void CursorSequential(benchmark::State& state) {
  const Trajectory& trajectory = BenchTrajectory();
  Trajectory::Cursor cursor(trajectory);
  SequentialTimes times(trajectory);
  for (auto _ : state) {
    Rigid3d pose = cursor.LocalFromBodyAt(times.Next());
    benchmark::DoNotOptimize(pose);
  }
  state.SetItemsProcessed(state.iterations());
}

void RandomAccessSequential(benchmark::State& state) {
  const Trajectory& trajectory = BenchTrajectory();
  SequentialTimes times(trajectory);
  for (auto _ : state) {
    Rigid3d pose = trajectory.LocalFromBodyAt(times.Next());
    benchmark::DoNotOptimize(pose);
  }
  state.SetItemsProcessed(state.iterations());
}

void RandomAccessShuffled(benchmark::State& state) {
  const Trajectory& trajectory = BenchTrajectory();
  const std::vector<double>& times = RandomTimes();
  std::size_t i = 0;
  for (auto _ : state) {
    Rigid3d pose = trajectory.LocalFromBodyAt(times[i]);
    benchmark::DoNotOptimize(pose);
    i = (i + 1) & (kRandomTimes - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void CursorShuffled(benchmark::State& state) {
  const Trajectory& trajectory = BenchTrajectory();
  const std::vector<double>& times = RandomTimes();
  Trajectory::Cursor cursor(trajectory);
  std::size_t i = 0;
  for (auto _ : state) {
    Rigid3d pose = cursor.LocalFromBodyAt(times[i]);
    benchmark::DoNotOptimize(pose);
    i = (i + 1) & (kRandomTimes - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

std::vector<bench::Ratio> Register() {
  // Built before timing starts.
  BenchTrajectory();
  RandomTimes();
  benchmark::RegisterBenchmark("interpolate/cursor_sequential", CursorSequential);
  benchmark::RegisterBenchmark("interpolate/random_access_sequential", RandomAccessSequential);
  benchmark::RegisterBenchmark("interpolate/random_access_shuffled", RandomAccessShuffled);
  benchmark::RegisterBenchmark("interpolate/cursor_shuffled", CursorShuffled);
  return {
      {"interpolate/cursor_sequential", "interpolate/random_access_sequential", "items_per_second",
       "cursor speed-up on point-ordered times"},
      {"interpolate/random_access_shuffled", "interpolate/random_access_sequential",
       "items_per_second", "random times relative to ordered ones (cache misses)"},
      {"interpolate/cursor_shuffled", "interpolate/random_access_shuffled", "items_per_second",
       "cursor fallback cost on random jumps"},
  };
}

}  // namespace
}  // namespace boresight

int main(int argc, char** argv) {
  return boresight::bench::RunWithRatios(argc, argv, boresight::Register);
}

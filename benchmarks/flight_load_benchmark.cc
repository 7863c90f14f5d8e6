// LoadFlightFromReader throughput (time offset, span filter, copy into the flight) against
// the bare fake reader it pulls from, in the same process:
//   fake_reader/N         the reader's batches, only counted (the cost of making the points)
//   fake_reader_append/N  the batches appended to one vector (reader + the unavoidable copy)
//   load/N                LoadFlightFromReader over the same reader
// N points over 10 s of LiDAR time; a straight 10 s, 100 Hz trajectory covers them with a
// 2.5 s LiDAR clock offset (as tests/core/flight uses).
//
//   boresight_bench_flight [Google Benchmark flags]

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "benchmarks/ratio_main.h"
#include "core/flight/flight.h"
#include "core/util/error.h"

namespace boresight {
namespace {

constexpr std::size_t kBatch = 20000;

// Emits `total` points evenly over [start_s, end_s) in batches, on the LiDAR's own clock.
class FakeLidarReader : public LidarReader {
 public:
  FakeLidarReader(double start_s, double end_s, std::uint64_t total)
      : start_(start_s), step_((end_s - start_s) / static_cast<double>(total)), total_(total) {}
  bool ReadBatch(LidarPoints* batch) override {
    batch->clear();
    if (emitted_ >= total_) return false;
    const std::uint64_t last = std::min<std::uint64_t>(emitted_ + kBatch, total_);
    for (std::uint64_t i = emitted_; i < last; ++i) {
      LidarPoint p;
      p.time_gps_sow = start_ + static_cast<double>(i) * step_;
      p.point_in_lidar_m = Eigen::Vector3f(1.0f, 2.0f, static_cast<float>(i % 16));
      p.laser_id = static_cast<std::uint8_t>(i % 16);
      batch->push_back(p);
    }
    emitted_ = last;
    stats_.points = emitted_;
    return true;
  }
  double FractionRead() const override {
    return static_cast<double>(emitted_) / static_cast<double>(total_);
  }
  const LidarReadStats& stats() const override { return stats_; }

 private:
  double start_, step_;
  std::uint64_t total_, emitted_ = 0;
  LidarReadStats stats_;
};

Trajectory StraightTrajectory() {
  std::vector<NavRecord> records;
  for (int i = 0; i <= 1000; ++i) {
    NavRecord r;
    r.time_gps_sow = 1000.0 + 0.01 * i;
    r.position = Geodetic{DegToRad(41.0), DegToRad(-8.0) + 1e-6 * i, 100.0};
    r.heading_rad = DegToRad(90.0);
    records.push_back(r);
  }
  return Trajectory(std::move(records), "trajectory.out");
}

FlightManifest FakeManifest() {
  FlightManifest manifest;
  manifest.name = "fake";
  manifest.lidar.path = "lidar.pcap";
  manifest.trajectory.path = "trajectory.out";
  manifest.lidar_time_offset_s = 2.5;
  return manifest;
}

// LiDAR clock span covered by the trajectory after the 2.5 s offset.
constexpr double kLidarStart = 997.5, kLidarEnd = 1007.5;

void FakeReaderOnly(benchmark::State& state) {
  const auto n = static_cast<std::uint64_t>(state.range(0));
  LidarPoints batch;
  std::uint64_t points = 0;
  for (auto _ : state) {
    FakeLidarReader reader(kLidarStart, kLidarEnd, n);
    while (reader.ReadBatch(&batch)) points += batch.size();
    benchmark::DoNotOptimize(batch.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
}

void FakeReaderAppend(benchmark::State& state) {
  const auto n = static_cast<std::uint64_t>(state.range(0));
  LidarPoints batch;
  std::uint64_t points = 0;
  for (auto _ : state) {
    FakeLidarReader reader(kLidarStart, kLidarEnd, n);
    LidarPoints all;
    while (reader.ReadBatch(&batch)) all.insert(all.end(), batch.begin(), batch.end());
    points += all.size();
    benchmark::DoNotOptimize(all.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
}

void Load(benchmark::State& state) {
  const auto n = static_cast<std::uint64_t>(state.range(0));
  const FlightManifest manifest = FakeManifest();
  const Trajectory trajectory = StraightTrajectory();
  const LoadFlightOptions options;
  std::uint64_t points = 0;
  try {
    for (auto _ : state) {
      FakeLidarReader reader(kLidarStart, kLidarEnd, n);
      const Flight flight = LoadFlightFromReader(manifest, trajectory, reader, options);
      points += flight.points.size();
      if (flight.points.size() != n) {
        state.SkipWithError("the loader dropped points inside the trajectory's span");
        break;
      }
    }
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
}

std::vector<bench::Ratio> Register() {
  std::vector<bench::Ratio> ratios;
  for (const std::int64_t n : {1000000, 10000000}) {
    const std::string arg = "/" + std::to_string(n);
    benchmark::RegisterBenchmark("fake_reader", FakeReaderOnly)
        ->Arg(n)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("fake_reader_append", FakeReaderAppend)
        ->Arg(n)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("load", Load)->Arg(n)->Unit(benchmark::kMillisecond);
    ratios.push_back({"load" + arg, "fake_reader" + arg, "items_per_second",
                      "loader + reader relative to the bare reader"});
    ratios.push_back({"load" + arg, "fake_reader_append" + arg, "items_per_second",
                      "loader relative to reader + plain append"});
  }
  return ratios;
}

}  // namespace
}  // namespace boresight

int main(int argc, char** argv) {
  return boresight::bench::RunWithRatios(argc, argv, boresight::Register);
}

// The LiDAR pass of a calibration, stage by stage, on one flight in the same process: how many
// raw returns per CPU second each added step leaves (items_per_second is per CPU second, so on
// one thread it is "per core"); sensor_points_per_s counts the sensor's points as its data
// sheet does (every measurement slot of a Velodyne data packet, 384 each, with or without a
// return: a VLP-16 makes 3e5 a second), per CPU second as well:
//   read_bytes        fread of the LiDAR file (page cache warm)             baseline
//   decode            StreamFlightPoints, points only counted (decoding, the time offset, the
//                     trajectory-span filter)
//   decode_pose       + every point's local_from_body from a Trajectory::Cursor
//   decode_pose_thin  + LineCloudBuilder on one thread over the segmented lines and the turns,
//                     as the calibration builds them: decoding + posing + voxel thinning
//   voxel_index/bricks      VoxelIndex::Insert of every admitted return's voxel key, line by
//                           line (the keys taken beforehand), against
//   voxel_index/flat_hash   the single-level hash of every voxel key it replaced    baseline
//   streamed          the calibration's own arrangement (reader thread, posing threads, the
//                     builder on a worker), wall time per return: what `boresight calibrate`'s
//                     "build line clouds" stage costs without the trajectory and the hashing
//
//   boresight_bench_line_clouds --flight=FLIGHT.yaml [Google Benchmark flags]
//
// Without --flight the demo flight is simulated (seed 1) into a scratch folder first.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "benchmarks/ratio_main.h"
#include "core/flight/flight.h"
#include "core/lidar/velodyne_packet.h"
#include "core/pipeline/pipeline.h"
#include "core/segmentation/flight_lines.h"
#include "core/segmentation/line_cloud.h"
#include "core/segmentation/voxel_index.h"
#include "core/sim/simulator.h"
#include "core/util/error.h"

namespace boresight {
namespace {

std::string g_manifest;
std::string g_scratch;  // the simulated demo's folder, removed at the end

// The flight without its points and the spans the calibration builds clouds of.
struct Setup {
  Flight flight;
  std::vector<FlightLine> spans;  // lines and turns, in time order
  PipelineOptions options;
};

const Setup& GetSetup() {
  static const Setup* setup = [] {
    auto s = new Setup;
    s->flight = LoadFlightWithoutPoints(g_manifest, LoadFlightOptions{});
    const SegmentationResult segmentation =
        SegmentFlightLines(s->flight.trajectory.records(), s->options.segmentation);
    s->spans = segmentation.lines;
    if (s->options.sampling.turn_points) {
      const std::vector<FlightLine> turns =
          TurnsBetween(segmentation.lines, s->options.sampling.turn_max_duration_s);
      s->spans.insert(s->spans.end(), turns.begin(), turns.end());
      std::sort(s->spans.begin(), s->spans.end(), [](const FlightLine& a, const FlightLine& b) {
        return a.begin_time_gps_sow < b.begin_time_gps_sow;
      });
    }
    return s;
  }();
  return *setup;
}

// The sensor's measurement slots in one read: a Velodyne data packet's 12 blocks x 32
// channels, returns or not; for other formats (sweeps, messages) the returns themselves.
std::uint64_t SensorPoints(const FlightLoadStats& stats) {
  if (!stats.lidar.data_unit.empty()) return stats.lidar.points;
  return stats.lidar.data_packets * kVelodyneBlocksPerPacket * kVelodyneChannelsPerBlock;
}

// Raw returns the reader delivers (what the other benchmarks count per second), and the
// sensor points of all iterations' reads.
void CountItems(benchmark::State& state, std::uint64_t points, std::uint64_t sensor_points) {
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
  state.counters["returns"] =
      benchmark::Counter(static_cast<double>(points) / static_cast<double>(state.iterations()));
  state.counters["sensor_points_per_s"] =
      benchmark::Counter(static_cast<double>(sensor_points), benchmark::Counter::kIsRate);
}

void ReadBytes(benchmark::State& state) {
  bench::ReadFileBytes(state, GetSetup().flight.manifest.lidar.path);
}

void Decode(benchmark::State& state) {
  const Setup& s = GetSetup();
  std::uint64_t points = 0, sensor_points = 0;
  for (auto _ : state) {
    sensor_points +=
        SensorPoints(StreamFlightPoints(s.flight.manifest, s.flight.trajectory, LoadFlightOptions{},
                                        [&](const LidarPoints& batch) { points += batch.size(); }));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(
      state.iterations() * std::filesystem::file_size(s.flight.manifest.lidar.path)));
  CountItems(state, points, sensor_points);
}

void DecodePose(benchmark::State& state) {
  const Setup& s = GetSetup();
  std::uint64_t points = 0, sensor_points = 0;
  double sum = 0.0;
  for (auto _ : state) {
    Trajectory::Cursor cursor(s.flight.trajectory);
    sensor_points += SensorPoints(StreamFlightPoints(
        s.flight.manifest, s.flight.trajectory, LoadFlightOptions{}, [&](const LidarPoints& batch) {
          for (const LidarPoint& p : batch) {
            const Rigid3d pose = cursor.LocalFromBodyAt(p.time_gps_sow);
            sum += (pose * p.point_in_lidar_m.cast<double>()).x();
          }
          points += batch.size();
        }));
  }
  benchmark::DoNotOptimize(sum);
  CountItems(state, points, sensor_points);
}

void DecodePoseThin(benchmark::State& state) {
  const Setup& s = GetSetup();
  LineCloudOptions options = s.options.line_cloud;
  options.threads = 1;
  std::uint64_t points = 0, kept = 0, sensor_points = 0;
  for (auto _ : state) {
    Trajectory::Cursor cursor(s.flight.trajectory);
    LineCloudBuilder builder(
        s.spans, [&cursor](double t) { return cursor.LocalPoseAt(t); },
        s.flight.manifest.initial_body_from_lidar.ToBodyFromLidar(), options);
    sensor_points += SensorPoints(StreamFlightPoints(
        s.flight.manifest, s.flight.trajectory, LoadFlightOptions{}, [&](const LidarPoints& batch) {
          builder.Add(batch.data(), batch.data() + batch.size());
          points += batch.size();
          builder.FinishLinesBefore(batch.front().time_gps_sow - kStreamLineFinishLagS);
        }));
    for (const LineCloud& cloud : builder.Finish()) kept += cloud.points.size();
  }
  CountItems(state, points, sensor_points);
  state.counters["kept"] =
      benchmark::Counter(static_cast<double>(kept) / static_cast<double>(state.iterations()));
}

// The voxel keys of the returns in each span, in reader order, as the builder takes them.
const std::vector<std::vector<std::uint64_t>>& KeysPerSpan() {
  static const std::vector<std::vector<std::uint64_t>>* keys = [] {
    const Setup& s = GetSetup();
    auto k = new std::vector<std::vector<std::uint64_t>>(s.spans.size());
    const Rigid3d extrinsics = s.flight.manifest.initial_body_from_lidar.ToBodyFromLidar();
    const LineCloudOptions& o = s.options.line_cloud;
    Trajectory::Cursor cursor(s.flight.trajectory);
    std::size_t span = 0;
    StreamFlightPoints(
        s.flight.manifest, s.flight.trajectory, LoadFlightOptions{}, [&](const LidarPoints& batch) {
          for (const LidarPoint& p : batch) {
            while (span < s.spans.size() && p.time_gps_sow > s.spans[span].end_time_gps_sow) {
              ++span;
            }
            if (span == s.spans.size()) return;
            if (!s.spans[span].Contains(p.time_gps_sow)) continue;
            const double r = p.point_in_lidar_m.cast<double>().norm();
            if (r < o.min_range_m || r > o.max_range_m) continue;
            const Eigen::Vector3d x = cursor.LocalFromBodyAt(p.time_gps_sow) *
                                      (extrinsics * p.point_in_lidar_m.cast<double>());
            (*k)[span].push_back(VoxelKey(x, 1.0 / o.voxel_size_m));
          }
        });
    return k;
  }();
  return *keys;
}

// The voxel index the bricks replaced: one open-addressing table of all voxel keys
// (multiplicative hash, linear probing, load <= 0.7).
class FlatVoxelHash {
 public:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::pair<std::uint32_t*, bool> Insert(std::uint64_t key, std::uint32_t value) {
    if (10 * (size_ + 1) > 7 * keys_.size()) Grow();
    std::size_t slot = Slot(key);
    while (keys_[slot] != kEmpty) {
      if (keys_[slot] == key) return {&values_[slot], false};
      slot = (slot + 1) & mask_;
    }
    keys_[slot] = key;
    values_[slot] = value;
    ++size_;
    return {&values_[slot], true};
  }
  std::size_t Bytes() const {
    return keys_.capacity() * sizeof(std::uint64_t) + values_.capacity() * sizeof(std::uint32_t);
  }

 private:
  std::size_t Slot(std::uint64_t key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  void Grow() {
    const std::size_t capacity = keys_.empty() ? 1024 : 2 * keys_.size();
    std::vector<std::uint64_t> old_keys(capacity, kEmpty);
    std::vector<std::uint32_t> old_values(capacity, 0);
    old_keys.swap(keys_);
    old_values.swap(values_);
    mask_ = capacity - 1;
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c >>= 1) --shift_;
    for (std::size_t i = 0; i < old_keys.size(); ++i) {
      if (old_keys[i] == kEmpty) continue;
      std::size_t slot = Slot(old_keys[i]);
      while (keys_[slot] != kEmpty) slot = (slot + 1) & mask_;
      keys_[slot] = old_keys[i];
      values_[slot] = old_values[i];
    }
  }
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> values_;
  std::size_t size_ = 0, mask_ = 0;
  int shift_ = 64;
};

template <typename Index>
void InsertKeys(benchmark::State& state) {
  const auto& keys = KeysPerSpan();
  std::uint64_t inserts = 0, kept = 0, bytes = 0;
  for (auto _ : state) {
    for (const std::vector<std::uint64_t>& span : keys) {
      Index index;
      std::uint32_t n = 0;
      for (std::uint64_t key : span) n += index.Insert(key, n).second ? 1 : 0;
      kept += n;
      inserts += span.size();
      bytes += index.Bytes();
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(inserts));
  state.counters["kept"] =
      benchmark::Counter(static_cast<double>(kept) / static_cast<double>(state.iterations()));
  state.counters["bytes_per_kept"] =  // the index's memory per kept voxel
      benchmark::Counter(static_cast<double>(bytes) /
                         static_cast<double>(std::max<std::uint64_t>(kept, 1)));
}

void Streamed(benchmark::State& state) {
  const Setup& s = GetSetup();
  std::uint64_t points = 0, sensor_points = 0;
  for (auto _ : state) {
    Trajectory::Cursor cursor(s.flight.trajectory);
    LineCloudBuilder builder(
        s.spans, [&cursor](double t) { return cursor.LocalPoseAt(t); },
        s.flight.manifest.initial_body_from_lidar.ToBodyFromLidar(), s.options.line_cloud);
    builder.PoseOnThreads([&s] {
      return PoseAtTime([cursor = Trajectory::Cursor(s.flight.trajectory)](double t) mutable {
        return cursor.LocalPoseAt(t);
      });
    });
    sensor_points += SensorPoints(StreamFlightPointsOnWorker(
        s.flight.manifest, s.flight.trajectory, LoadFlightOptions{}, [&](const LidarPoints& batch) {
          builder.Add(batch.data(), batch.data() + batch.size());
          points += batch.size();
          builder.FinishLinesBefore(batch.front().time_gps_sow - kStreamLineFinishLagS);
        }));
    benchmark::DoNotOptimize(builder.Finish());
  }
  CountItems(state, points, sensor_points);
}

std::vector<bench::Ratio> Register() {
  benchmark::RegisterBenchmark("read_bytes", ReadBytes)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("decode", Decode)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("decode_pose", DecodePose)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("decode_pose_thin", DecodePoseThin)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("voxel_index/bricks", InsertKeys<VoxelIndex>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("voxel_index/flat_hash", InsertKeys<FlatVoxelHash>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("streamed", Streamed)->UseRealTime()->Unit(benchmark::kMillisecond);
  return {
      {"decode", "read_bytes", "bytes_per_second", "file bytes/s decoded relative to read"},
      {"decode_pose", "decode", "items_per_second", "returns/s with posing relative to decoding"},
      {"decode_pose_thin", "decode", "items_per_second",
       "returns/s through decoding + posing + thinning relative to decoding"},
      {"voxel_index/bricks", "voxel_index/flat_hash", "items_per_second",
       "voxel inserts/s of the brick index relative to the flat hash it replaced"},
      {"streamed", "decode_pose_thin", "items_per_second",
       "returns per second as calibrate streams them relative to one thread's CPU second"},
  };
}

bool ParseArgs(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--flight=", 0) == 0) {
      g_manifest = arg.substr(std::strlen("--flight="));
    } else {
      std::fprintf(stderr,
                   "unknown argument '%s'\nusage: %s [--flight=FLIGHT.yaml] [Google "
                   "Benchmark flags]\n",
                   arg.c_str(), argv[0]);
      return false;
    }
  }
  if (g_manifest.empty()) {
    g_scratch = (std::filesystem::temp_directory_path() /
                 ("boresight-bench-line-clouds-" + std::to_string(::getpid())))
                    .string();
    std::fprintf(stderr, "simulating the demo flight (seed 1) into %s ...\n", g_scratch.c_str());
    SimulationOptions sim = ScenarioOptions("demo");
    sim.seed = 1;
    g_manifest = SimulateFlight(sim, g_scratch).manifest_path;
  }
  return true;
}

}  // namespace
}  // namespace boresight

int main(int argc, char** argv) {
  const int code =
      boresight::bench::RunWithRatios(argc, argv, boresight::Register, boresight::ParseArgs);
  if (!boresight::g_scratch.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(boresight::g_scratch, ignored);
  }
  return code;
}

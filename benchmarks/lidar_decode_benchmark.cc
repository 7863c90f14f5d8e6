// Velodyne pcap decoding speed (OpenLidarReader) against two baselines on the same file in the
// same process: reading the file's bytes (fread into a buffer; the page cache is warm after
// the first pass) and walking its pcap records and UDP headers without decoding.
//
//   boresight_bench_lidar [--capture=path.pcap ...] [Google Benchmark flags]
//
// Without --capture, the real sample captures under BORESIGHT_REAL_DATA_DIR are used.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "benchmarks/ratio_main.h"
#include "core/lidar/lidar_reader.h"
#include "core/lidar/pcap_stream.h"
#include "core/util/error.h"

namespace boresight {
namespace {

std::vector<std::string> g_captures;

LidarReaderOptions DecodeOptions() {
  LidarReaderOptions options;
  options.model = "auto";
  options.min_range_m = 0.0;
  return options;
}

std::uint64_t FileBytes(const std::string& path) {
  return static_cast<std::uint64_t>(std::filesystem::file_size(path));
}

void PcapFraming(benchmark::State& state, const std::string& path) {
  std::uint64_t records = 0, udp_bytes = 0;
  try {
    for (auto _ : state) {
      PcapStream stream(path);
      PcapRecord record;
      UdpDatagram udp;
      while (stream.Next(&record)) {
        ++records;
        if (ExtractUdp(stream.link_type(), record.data, record.captured_bytes, &udp)) {
          udp_bytes += udp.size;
        }
      }
    }
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  benchmark::DoNotOptimize(udp_bytes);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * FileBytes(path)));
  state.counters["records"] =
      benchmark::Counter(static_cast<double>(records) / static_cast<double>(state.iterations()));
}

void Decode(benchmark::State& state, const std::string& path) {
  const LidarReaderOptions options = DecodeOptions();
  std::uint64_t points = 0;
  LidarPoints batch;
  std::string model;
  try {
    for (auto _ : state) {
      auto reader = OpenLidarReader(path, options);
      while (reader->ReadBatch(&batch)) points += batch.size();
      model = reader->stats().sensor_model;
    }
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * FileBytes(path)));
  state.SetLabel(model);
}

std::string Stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

std::vector<bench::Ratio> Ratios() {
  std::vector<bench::Ratio> ratios;
  for (const std::string& path : g_captures) {
    const std::string stem = Stem(path);
    ratios.push_back({"decode/" + stem, "read_bytes/" + stem, "bytes_per_second",
                      "file bytes/s of a full decode relative to reading the bytes"});
    ratios.push_back({"pcap_framing/" + stem, "read_bytes/" + stem, "bytes_per_second",
                      "pcap record + UDP walk relative to reading the bytes"});
  }
  return ratios;
}

bool ParseArgs(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--capture=", 0) == 0) {
      g_captures.push_back(arg.substr(std::strlen("--capture=")));
    } else {
      std::fprintf(stderr,
                   "unknown argument '%s'\nusage: %s [--capture=path.pcap ...] [Google "
                   "Benchmark flags]\n",
                   arg.c_str(), argv[0]);
      return false;
    }
  }
  if (g_captures.empty()) {
    const std::string data = BORESIGHT_REAL_DATA_DIR;
    g_captures = {data + "/veloview-testing/vlp-16-test-90deg-1-50-frames.pcap",
                  data + "/veloview-testing/monterey-first-100-packets.pcap",
                  data + "/mrpt-velodyne/sample_velodyne_vlp16_gps.pcap"};
  }
  for (const std::string& path : g_captures) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) {
      std::fprintf(stderr, "error: %s: not a readable file\n", path.c_str());
      return false;
    }
  }
  return true;
}

std::vector<bench::Ratio> Register() {
  for (const std::string& path : g_captures) {
    const std::string stem = Stem(path);
    benchmark::RegisterBenchmark(("read_bytes/" + stem).c_str(), bench::ReadFileBytes, path);
    benchmark::RegisterBenchmark(("pcap_framing/" + stem).c_str(), PcapFraming, path);
    benchmark::RegisterBenchmark(("decode/" + stem).c_str(), Decode, path);
  }
  return Ratios();
}

}  // namespace
}  // namespace boresight

int main(int argc, char** argv) {
  return boresight::bench::RunWithRatios(argc, argv, boresight::Register, boresight::ParseArgs);
}

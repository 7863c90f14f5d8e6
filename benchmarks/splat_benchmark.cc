// The 3D view's CPU point renderer (ui/view3d/point_splat.h) against copying the same
// positions, in the same process. The cloud: 2 M points in scan order over a 200 m x 150 m
// site with 2 m of relief, seen from above in perspective (as the studio shows a flight).
//   copy_positions            memcpy of the points' x, y, z (the least a renderer must read)
//   splat/<threads>/<w>x<h>   PointSplatter::Splat into a w x h image, 2-pixel dots
//   resolve/<w>x<h>           SplatImage::Resolve: the image's colours and depths
//   boresight_bench_splat [Google Benchmark flags]

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "benchmarks/ratio_main.h"
#include "ui/view3d/point_splat.h"

namespace boresight {
namespace {

constexpr std::size_t kPoints = 2000000;

struct Cloud {
  std::vector<float> xyz;
  std::vector<std::uint8_t> rgb;
};

const Cloud& TheCloud() {
  static const Cloud cloud = [] {
    Cloud c;
    c.xyz.resize(3 * kPoints);
    c.rgb.resize(3 * kPoints);
    std::mt19937 rng(3);
    std::normal_distribution<float> relief(0.0f, 2.0f);
    for (std::size_t i = 0; i < kPoints; ++i) {
      // Scan lines of 2000 points across the site, one after another along it.
      c.xyz[3 * i] = -100.0f + 200.0f * static_cast<float>(i % 2000) / 2000.0f;
      c.xyz[3 * i + 1] = -75.0f + 150.0f * static_cast<float>(i) / kPoints;
      c.xyz[3 * i + 2] = relief(rng);
      for (int k = 0; k < 3; ++k) c.rgb[3 * i + k] = static_cast<std::uint8_t>(i * (k + 1));
    }
    return c;
  }();
  return cloud;
}

// World to clip: a camera 250 m above the site's centre looking down (OpenGL's perspective
// with a 60 degree view, near 100 m, far 400 m), row-major.
void Camera(int width, int height, double m[16]) {
  const double f = 1.0 / std::tan(0.5 * 60.0 * 3.14159265358979 / 180.0);
  const double aspect = static_cast<double>(width) / height;
  const double n = 100.0, fa = 400.0, eye = 250.0;
  const double rows[16] = {f / aspect,
                           0,
                           0,
                           0,
                           0,
                           f,
                           0,
                           0,
                           0,
                           0,
                           (fa + n) / (n - fa),
                           2 * fa * n / (n - fa) - (fa + n) / (n - fa) * eye,
                           0,
                           0,
                           -1,
                           eye};
  std::memcpy(m, rows, sizeof rows);
}

void CopyPositions(benchmark::State& state) {
  const Cloud& c = TheCloud();
  std::vector<float> copy(c.xyz.size());
  for (auto _ : state) {
    std::memcpy(copy.data(), c.xyz.data(), c.xyz.size() * sizeof(float));
    benchmark::DoNotOptimize(copy.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kPoints));
}

void Splat(benchmark::State& state, int threads, int width, int height) {
  const Cloud& c = TheCloud();
  ui::PointSplatter splatter(threads);
  ui::SplatImage image;
  double m[16];
  Camera(width, height, m);
  for (auto _ : state) {
    splatter.Splat(c.xyz.data(), kPoints, m, width, height, 2, &image);
    benchmark::DoNotOptimize(&image);
  }
  std::size_t covered = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) covered += image.at(x, y) != ui::SplatImage::kEmpty;
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kPoints));
  state.counters["covered_pixels"] = static_cast<double>(covered);
}

void Resolve(benchmark::State& state, int width, int height) {
  const Cloud& c = TheCloud();
  ui::PointSplatter splatter(1);
  ui::SplatImage image;
  double m[16];
  Camera(width, height, m);
  splatter.Splat(c.xyz.data(), kPoints, m, width, height, 2, &image);
  std::vector<std::uint32_t> rgba;
  std::vector<float> depth;
  for (auto _ : state) {
    image.Resolve(c.rgb.data(), kPoints, &rgba, &depth);
    benchmark::DoNotOptimize(rgba.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(width) * height);
}

std::vector<bench::Ratio> Register() {
  benchmark::RegisterBenchmark("copy_positions", CopyPositions)->Unit(benchmark::kMillisecond);
  std::vector<bench::Ratio> ratios;
  for (const auto& [w, h] : {std::pair<int, int>{460, 860}, {1280, 1024}}) {
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    for (int threads : {1, 2}) {
      benchmark::RegisterBenchmark(("splat/" + std::to_string(threads) + "/" + size).c_str(), Splat,
                                   threads, w, h)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
    benchmark::RegisterBenchmark(("resolve/" + size).c_str(), Resolve, w, h)
        ->Unit(benchmark::kMillisecond);
    ratios.push_back({"splat/1/" + size, "copy_positions", "items_per_second",
                      "points/s drawn on one thread relative to copying their positions"});
    ratios.push_back({"splat/2/" + size, "splat/1/" + size, "items_per_second",
                      "two threads relative to one (wall time)"});
  }
  return ratios;
}

}  // namespace
}  // namespace boresight

int main(int argc, char** argv) {
  return boresight::bench::RunWithRatios(argc, argv, boresight::Register);
}

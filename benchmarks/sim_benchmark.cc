// Simulator speed, in the same process:
//   raycast/<scene>/bvh          RayCaster::Cast (the simulator's BVH)
//   raycast/<scene>/brute_force  Moller-Trumbore over every triangle, the same rays
//   simulate/<scenario>          SimulateFlight of a scenario (whole flight, or its first
//                                --seconds), files written to a scratch folder; firings/s
//                                and returns/s
// Scenes are those of the scenarios (demo: urban 120 m block; thesis: planes3). Rays start
// 30-70 m above the block and point downwards at random, like the scanner's lower half.
//
//   boresight_bench_sim [--seconds=S] [Google Benchmark flags]

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "benchmarks/ratio_main.h"
#include "core/sim/ray_caster.h"
#include "core/sim/simulator.h"
#include "core/util/error.h"

namespace boresight {
namespace {

constexpr double kMinRangeM = 0.5, kMaxRangeM = 100.0;
constexpr int kRays = 4096;
double g_simulated_seconds = 0.0;  // 0 = the whole scenario

struct Ray {
  Eigen::Vector3d origin, direction;
};

std::vector<Ray> MakeRays(double half_size_m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> xy(-half_size_m, half_size_m), z(30.0, 70.0);
  std::normal_distribution<double> gauss;
  std::vector<Ray> rays(kRays);
  for (Ray& r : rays) {
    r.origin = Eigen::Vector3d(xy(rng), xy(rng), z(rng));
    r.direction = Eigen::Vector3d(gauss(rng), gauss(rng), -std::abs(gauss(rng))).normalized();
  }
  return rays;
}

// Nearest hit with range in (min, max], by testing every triangle.
bool BruteForceCast(const Scene& scene, const Ray& ray, double* range_m) {
  double best = kMaxRangeM;
  bool hit = false;
  for (int i = 0; i < scene.size(); ++i) {
    const SceneTriangle& t = scene.triangle(i);
    const Eigen::Vector3d e1 = t.b - t.a, e2 = t.c - t.a;
    const Eigen::Vector3d p = ray.direction.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d s = ray.origin - t.a;
    const double u = s.dot(p) * inv;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = ray.direction.dot(q) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    const double range = e2.dot(q) * inv;
    if (range > kMinRangeM && range <= best) {
      best = range;
      hit = true;
    }
  }
  *range_m = best;
  return hit;
}

struct SceneCase {
  Scene scene;
  std::vector<Ray> rays;
  int disagreements = 0;  // rays where the BVH's hit or range differs from brute force
};

SceneCase MakeCase(const std::string& scenario) {
  const SimulationOptions options = ScenarioOptions(scenario);
  SceneCase c{BuildScene(options), {}};
  const double half =
      options.scene == "urban" ? 0.5 * options.urban.size_m : 0.5 * options.planes3.size_m;
  c.rays = MakeRays(half, 11);
  if (options.scene != "urban") {
    // planes3 has its corner at the origin and extends into +x, +y.
    for (Ray& r : c.rays) r.origin.head<2>() += Eigen::Vector2d(half, half);
  }
  // Both methods must see the same hits, or the comparison means nothing.
  const RayCaster caster(c.scene);
  for (const Ray& ray : c.rays) {
    double range = 0.0;
    RayHit hit;
    const bool reference = BruteForceCast(c.scene, ray, &range);
    const bool got = caster.Cast(ray.origin, ray.direction, kMinRangeM, kMaxRangeM, &hit);
    if (got != reference || (got && std::abs(hit.range_m - range) > 1e-9)) ++c.disagreements;
  }
  return c;
}

// Each iteration casts every ray of the case once (items = rays).
void CastBvh(benchmark::State& state, const SceneCase* c) {
  if (c->disagreements > 0) {
    state.SkipWithError("the BVH and brute force disagree on some rays");
    return;
  }
  const RayCaster caster(c->scene);
  std::int64_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (const Ray& ray : c->rays) {
      RayHit hit;
      hits += caster.Cast(ray.origin, ray.direction, kMinRangeM, kMaxRangeM, &hit);
      benchmark::DoNotOptimize(hit);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(c->rays.size()));
  state.counters["hits"] = static_cast<double>(hits);
  state.counters["triangles"] = c->scene.size();
}

void CastBruteForce(benchmark::State& state, const SceneCase* c) {
  if (c->disagreements > 0) {
    state.SkipWithError("the BVH and brute force disagree on some rays");
    return;
  }
  std::int64_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (const Ray& ray : c->rays) {
      double range = 0.0;
      hits += BruteForceCast(c->scene, ray, &range);
      benchmark::DoNotOptimize(range);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(c->rays.size()));
  state.counters["hits"] = static_cast<double>(hits);
  state.counters["triangles"] = c->scene.size();
}

void Simulate(benchmark::State& state, const std::string& scenario) {
  SimulationOptions options = ScenarioOptions(scenario);
  options.max_duration_s = g_simulated_seconds;  // 0 keeps the whole flight
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("boresight-bench-sim-" + std::to_string(::getpid()));
  std::uint64_t firings = 0, points = 0;
  double flight_s = 0.0;
  try {
    for (auto _ : state) {
      const SimulationSummary summary = SimulateFlight(options, dir.string());
      firings += summary.firings;
      points += summary.points;
      flight_s += summary.flight_duration_s;
    }
  } catch (const Error& e) {
    state.SkipWithError(e.what());
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  state.SetItemsProcessed(static_cast<std::int64_t>(firings));
  state.counters["returns_per_second"] =
      benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
  state.counters["flight_s_per_cpu_s"] = benchmark::Counter(flight_s, benchmark::Counter::kIsRate);
}

bool ParseArgs(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--seconds=", 0) == 0) {
      g_simulated_seconds = std::atof(arg.c_str() + std::strlen("--seconds="));
      if (g_simulated_seconds >= 0.0 && std::isfinite(g_simulated_seconds)) continue;
    }
    std::fprintf(stderr,
                 "bad argument '%s'\nusage: %s [--seconds=S (0 = whole flight)] [Google "
                 "Benchmark flags]\n",
                 arg.c_str(), argv[0]);
    return false;
  }
  return true;
}

std::vector<bench::Ratio> Register() {
  static const SceneCase urban = MakeCase("demo");
  static const SceneCase planes3 = MakeCase("thesis");
  benchmark::RegisterBenchmark("raycast/urban/bvh", CastBvh, &urban);
  benchmark::RegisterBenchmark("raycast/urban/brute_force", CastBruteForce, &urban);
  benchmark::RegisterBenchmark("raycast/planes3/bvh", CastBvh, &planes3);
  benchmark::RegisterBenchmark("raycast/planes3/brute_force", CastBruteForce, &planes3);
  for (const char* scenario : {"demo", "thesis"}) {
    benchmark::RegisterBenchmark((std::string("simulate/") + scenario).c_str(), Simulate,
                                 std::string(scenario))
        ->Unit(benchmark::kSecond)
        ->Iterations(1);
  }
  return {
      {"raycast/urban/bvh", "raycast/urban/brute_force", "items_per_second",
       "BVH speed-up over testing every triangle"},
      {"raycast/planes3/bvh", "raycast/planes3/brute_force", "items_per_second",
       "BVH relative to brute force on a 6-triangle scene"},
      {"simulate/demo", "raycast/urban/bvh", "items_per_second",
       "whole simulator firings/s relative to bare BVH casts/s"},
  };
}

}  // namespace
}  // namespace boresight

int main(int argc, char** argv) {
  return boresight::bench::RunWithRatios(argc, argv, boresight::Register, boresight::ParseArgs);
}

// Plane detection speed (the calibration's most expensive stage) against georeferencing the
// same line, in the same process. Set-up (not timed): the demo scenario is simulated into a
// scratch folder, loaded, segmented and turned into line clouds (PipelineOptions defaults);
// the line with the most points is used.
//   georeference              GeoreferenceLine with the true extrinsics (points/s)
//   re_pose                   RePoseLineCloud on that line (every point's pose taken from the
//                             trajectory again, at corrections 1 ms apart in turn): what a
//                             cloud that kept no poses would pay per pass on top of georeference
//   detect/<method>/truth     DetectPlanes on that line georeferenced with the truth
//   detect/ransac/initial     ... with the scenario's initial guess (warped planes)
//   detect/ransac/first_round ... with the initial guess and the first round's threshold
//                             (PipelineOptions::initial_detection_factor)
//   detect/ransac/truth_whole_consensus  baseline: the same with planes.consensus_cell_m = 0
//                             (models drawn from the whole line, today's connected pieces)
//   detect/ransac/truth_before_local_consensus  baseline: the detection before local consensus
//                             (whole line, PCL kd-tree clustering; see
//                             plane_detection_before_local_consensus.h)
//   thesis_sacsegmentation    baseline: the thesis's detection, PCL SACSegmentation (RANSAC,
//                             7 cm, 500 iterations) extracting planes one after another from
//                             the whole line cloud (no thinning, no splitting into pieces)
//
// Counters: planes, points (input), in_planes (points of the planes kept), rms_mm (mean refit
// RMS of the planes).
//   boresight_bench_planes [--scenario=demo] [Google Benchmark flags]

#include <benchmark/benchmark.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "benchmarks/plane_detection_before_local_consensus.h"
#include "benchmarks/ratio_main.h"
#include "core/flight/flight.h"
#include "core/pipeline/pipeline.h"
#include "core/sim/simulator.h"
#include "core/util/error.h"

namespace boresight {
namespace {

std::string g_scenario = "demo";

struct Case {
  LineCloud cloud;  // the largest line
  Extrinsics truth, initial;
  PipelineOptions options;
  std::vector<Eigen::Vector3d> points_truth, points_initial;
};

Case MakeCase() {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("boresight-bench-planes-" + std::to_string(::getpid()));
  Case c;
  try {
    const SimulationOptions sim = ScenarioOptions(g_scenario);
    std::fprintf(stderr, "set-up: simulating %s, loading, building line clouds\n",
                 g_scenario.c_str());
    const SimulationSummary summary = SimulateFlight(sim, dir.string());
    const Flight flight = LoadFlight(summary.manifest_path, LoadFlightOptions());
    const SegmentationResult segmentation = SegmentFlight(flight, c.options.segmentation);
    std::vector<LineCloud> clouds =
        BuildLineClouds(flight, segmentation.lines, c.options.line_cloud);
    std::size_t best = 0;
    for (std::size_t i = 0; i < clouds.size(); ++i) {
      if (clouds[i].points.size() > clouds[best].points.size()) best = i;
    }
    if (clouds.empty() || clouds[best].points.empty()) {
      throw Error("the " + g_scenario + " flight gave no line with points");
    }
    c.cloud = std::move(clouds[best]);
    c.truth = sim.truth_body_from_lidar;
    c.initial = sim.initial_body_from_lidar;
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
    throw;
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  GeoreferenceLine(c.cloud, c.truth.ToBodyFromLidar(), &c.points_truth);
  GeoreferenceLine(c.cloud, c.initial.ToBodyFromLidar(), &c.points_initial);
  return c;
}

void Georeference(benchmark::State& state, const Case* c) {
  const Rigid3d body_from_lidar = c->truth.ToBodyFromLidar();
  std::vector<Eigen::Vector3d> points;
  for (auto _ : state) {
    GeoreferenceLine(c->cloud, body_from_lidar, &points);
    benchmark::DoNotOptimize(points.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(c->cloud.points.size()));
}

void RePose(benchmark::State& state, const Case* c) {
  LineCloud cloud = c->cloud;
  if (cloud.trajectory == nullptr) {
    state.SkipWithError("the line cloud has no trajectory");
    return;
  }
  double correction_s = cloud.time_offset_correction_s;
  for (auto _ : state) {
    correction_s = correction_s == 0.0 ? 0.001 : 0.0;
    RePoseLineCloud(&cloud, correction_s);
    benchmark::DoNotOptimize(cloud.points.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cloud.points.size()));
}

using DetectFunction = PlaneDetectionResult (*)(const std::vector<Eigen::Vector3d>&, int,
                                                const PlaneDetectionOptions&);

PlaneDetectionResult DetectToday(const std::vector<Eigen::Vector3d>& points, int line_id,
                                 const PlaneDetectionOptions& options) {
  return DetectPlanes(points, line_id, options);
}

void DetectWith(benchmark::State& state, const Case* c, const std::vector<Eigen::Vector3d>* points,
                const PlaneDetectionOptions& options, DetectFunction detect) {
  PlaneDetectionResult result;
  try {
    for (auto _ : state) {
      result = detect(*points, c->cloud.line.id, options);
    }
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  double rms = 0;
  for (const DetectedPlane& p : result.planes) rms += p.rms_m;
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points->size()));
  state.counters["planes"] = static_cast<double>(result.planes.size());
  state.counters["points"] = static_cast<double>(points->size());
  state.counters["in_planes"] = static_cast<double>(result.points_in_planes);
  state.counters["rms_mm"] = result.planes.empty() ? 0 : 1000 * rms / result.planes.size();
}

void Detect(benchmark::State& state, const Case* c, const std::vector<Eigen::Vector3d>* points,
            PlaneDetectionOptions options) {
  DetectWith(state, c, points, options, DetectToday);
}

void DetectBeforeLocalConsensus(benchmark::State& state, const Case* c,
                                const std::vector<Eigen::Vector3d>* points,
                                PlaneDetectionOptions options) {
  DetectWith(state, c, points, options, bench::DetectPlanesBeforeLocalConsensus);
}

// The thesis's plane detection (section 4.4): SACSegmentation on the whole line cloud, the
// largest plane extracted and removed, again, with the same stop rules as DetectPlanes
// (max_planes, stop_fraction, min_points).
void ThesisDetect(benchmark::State& state, const Case* c,
                  const std::vector<Eigen::Vector3d>* points, PlaneDetectionOptions options) {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const auto& p : *points) origin += p;
  origin /= static_cast<double>(points->size());
  std::size_t planes = 0, in_planes = 0;
  for (auto _ : state) {
    planes = in_planes = 0;
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    for (const auto& p : *points) {
      const Eigen::Vector3f q = (p - origin).cast<float>();
      cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    }
    const std::size_t stop_below = std::max<std::size_t>(
        options.min_points, static_cast<std::size_t>(options.stop_fraction * cloud->size()));
    pcl::SACSegmentation<pcl::PointXYZ> segmentation;
    segmentation.setModelType(pcl::SACMODEL_PLANE);
    segmentation.setMethodType(pcl::SAC_RANSAC);
    segmentation.setDistanceThreshold(options.distance_threshold_m);
    segmentation.setMaxIterations(options.max_iterations);
    segmentation.setOptimizeCoefficients(true);
    while (cloud->size() >= stop_below && static_cast<int>(planes) < options.max_planes) {
      pcl::PointIndices inliers;
      pcl::ModelCoefficients coefficients;
      segmentation.setInputCloud(cloud);
      segmentation.segment(inliers, coefficients);
      if (inliers.indices.size() < static_cast<std::size_t>(options.min_points)) break;
      ++planes;
      in_planes += inliers.indices.size();
      std::vector<char> used(cloud->size(), 0);
      for (int i : inliers.indices) used[i] = 1;
      pcl::PointCloud<pcl::PointXYZ>::Ptr rest(new pcl::PointCloud<pcl::PointXYZ>);
      rest->reserve(cloud->size() - inliers.indices.size());
      for (std::size_t i = 0; i < cloud->size(); ++i) {
        if (!used[i]) rest->push_back((*cloud)[i]);
      }
      cloud = rest;
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points->size()));
  state.counters["planes"] = static_cast<double>(planes);
  state.counters["points"] = static_cast<double>(points->size());
  state.counters["in_planes"] = static_cast<double>(in_planes);
  (void)c;
}

bool ParseArgs(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--scenario=", 0) == 0) {
      g_scenario = arg.substr(std::strlen("--scenario="));
      continue;
    }
    std::fprintf(stderr,
                 "bad argument '%s'\nusage: %s [--scenario=demo] [Google Benchmark flags]\n",
                 arg.c_str(), argv[0]);
    return false;
  }
  return true;
}

std::vector<bench::Ratio> Register() {
  static const Case c = MakeCase();
  std::fprintf(stderr, "line %d: %zu points\n", c.cloud.line.id, c.cloud.points.size());
  const PlaneDetectionOptions defaults = c.options.planes;
  benchmark::RegisterBenchmark("georeference", Georeference, &c)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("re_pose", RePose, &c)->Unit(benchmark::kMillisecond);
  std::vector<bench::Ratio> ratios;
  ratios.push_back({"re_pose", "georeference", "items_per_second",
                    "points/s of taking the poses again relative to georeferencing them"});
  for (const SacMethod method : {SacMethod::kRansac, SacMethod::kMsac, SacMethod::kProsac}) {
    PlaneDetectionOptions options = defaults;
    options.method = method;
    std::string name = ToString(method);
    for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    benchmark::RegisterBenchmark(("detect/" + name + "/truth").c_str(), Detect, &c, &c.points_truth,
                                 options)
        ->Unit(benchmark::kMillisecond);
    ratios.push_back({"detect/" + name + "/truth", "georeference", "items_per_second",
                      "points/s of plane detection relative to georeferencing the same line"});
  }
  PlaneDetectionOptions whole = defaults;
  whole.consensus_cell_m = 0;
  benchmark::RegisterBenchmark("detect/ransac/truth_whole_consensus", Detect, &c, &c.points_truth,
                               whole)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("detect/ransac/truth_before_local_consensus",
                               DetectBeforeLocalConsensus, &c, &c.points_truth, defaults)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("thesis_sacsegmentation", ThesisDetect, &c, &c.points_truth,
                               defaults)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1);
  ratios.push_back({"detect/ransac/truth", "detect/ransac/truth_whole_consensus",
                    "items_per_second",
                    "local consensus relative to drawing models from the whole line"});
  ratios.push_back({"detect/ransac/truth", "detect/ransac/truth_before_local_consensus",
                    "items_per_second",
                    "detection relative to the path before local consensus (whole line, "
                    "kd-tree clustering)"});
  ratios.push_back({"detect/ransac/truth", "thesis_sacsegmentation", "items_per_second",
                    "detection relative to the thesis's SACSegmentation on the whole line"});
  benchmark::RegisterBenchmark("detect/ransac/initial", Detect, &c, &c.points_initial, defaults)
      ->Unit(benchmark::kMillisecond);
  PlaneDetectionOptions first_round = defaults;
  first_round.distance_threshold_m *= c.options.initial_detection_factor;
  benchmark::RegisterBenchmark("detect/ransac/first_round", Detect, &c, &c.points_initial,
                               first_round)
      ->Unit(benchmark::kMillisecond);
  ratios.push_back({"detect/ransac/initial", "detect/ransac/truth", "items_per_second",
                    "detection on planes warped by the initial guess relative to sharp ones"});
  ratios.push_back({"detect/ransac/first_round", "detect/ransac/truth", "items_per_second",
                    "first-round threshold on the initial guess relative to the truth"});
  return ratios;
}

}  // namespace
}  // namespace boresight

int main(int argc, char** argv) {
  return boresight::bench::RunWithRatios(argc, argv, boresight::Register, boresight::ParseArgs);
}

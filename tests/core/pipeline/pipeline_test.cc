#include "core/pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <random>
#include <set>

#include "core/pipeline/pipeline_internal.h"
#include "core/util/error.h"
#include "tests/core/calibration/synthetic_flight.h"

namespace boresight {
namespace {

using testing::MakeSyntheticFlight;
using testing::RichSpec;

PipelineOptions FastOptions() {
  PipelineOptions options;
  options.planes.max_planes = 12;
  options.planes.voxel_size_m = 0.3;
  options.sampling.max_points_per_plane = 300;
  options.max_outer_iterations = 3;
  return options;
}

class CountingObserver : public CalibrationObserver {
 public:
  void OnSolverIteration(int, const SolverIteration&) override { ++solver_iterations; }
  void OnOuterIteration(const OuterIteration&) override { ++outer_iterations; }
  bool IsCancelRequested() const override {
    return cancel_after >= 0 && solver_iterations >= cancel_after;
  }
  int solver_iterations = 0;
  int outer_iterations = 0;
  int cancel_after = -1;
};

testing::SyntheticFlightSpec Spec(unsigned seed) {
  auto spec = RichSpec(seed);
  spec.azimuth_step_deg = 0.5;
  for (auto& line : spec.lines) line.duration_s = 10.0;  // keeps the suite fast
  spec.scan_rate_hz = 10;
  return spec;
}

TEST(Pipeline, RecoversAnglesFromAWrongStartOnSyntheticFlight) {
  for (unsigned seed : {11u}) {
    const auto spec = Spec(seed);
    const auto flight = MakeSyntheticFlight(spec);
    Extrinsics initial = spec.truth;
    initial.roll_deg -= 1.5;
    initial.pitch_deg += 1.0;
    initial.yaw_deg -= 2.0;
    initial.y_m += 0.1;
    CountingObserver observer;
    const CalibrationResult result =
        RunCalibrationOnClouds(flight.clouds, initial, FastOptions(), {}, &observer);
    ASSERT_TRUE(result.usable) << result.message;
    if (seed == 11u) std::cout << result.BriefReport();
    const auto sigma = result.solve.Sigma();
    for (int i = 0; i < 6; ++i) {
      const double error = std::abs(result.estimate[i] - spec.truth[i]);
      EXPECT_LE(error, 3 * sigma[i] + 1e-9) << Extrinsics::ParameterName(i);
      if (i < 3) {
        EXPECT_LT(error, 0.01) << Extrinsics::ParameterName(i);
      }
    }
    EXPECT_GT(observer.solver_iterations, 0);
    EXPECT_EQ(observer.outer_iterations, static_cast<int>(result.history.size()));
    ASSERT_FALSE(result.line_pairs.empty());
    for (const auto& pair : result.line_pairs) EXPECT_LT(pair.mean_after_m, pair.mean_before_m);
  }
}

TEST(Pipeline, IsDeterministic) {
  const auto spec = Spec(13);
  const auto flight = MakeSyntheticFlight(spec);
  Extrinsics initial = spec.truth;
  initial.yaw_deg += 1.0;
  const auto a = RunCalibrationOnClouds(flight.clouds, initial, FastOptions());
  const auto b = RunCalibrationOnClouds(flight.clouds, initial, FastOptions());
  ASSERT_TRUE(a.usable);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(a.estimate[i], b.estimate[i]);
}

// The repeatability check: a flight that repeats itself agrees within 3 sigma...
// The planes, and so the result, are the same bits whatever the number of detection threads.
TEST(Pipeline, ResultIsBitIdenticalForAnyNumberOfDetectionThreads) {
  const auto spec = Spec(3u);
  const auto flight = MakeSyntheticFlight(spec);
  const Extrinsics initial = spec.truth;
  std::vector<CalibrationResult> results;
  for (int threads : {1, 2, 3}) {
    PipelineOptions options = FastOptions();
    options.planes.threads = threads;
    results.push_back(RunCalibrationOnClouds(flight.clouds, initial, options));
    ASSERT_TRUE(results.back().usable) << results.back().message;
  }
  for (std::size_t k = 1; k < results.size(); ++k) {
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(results[k].estimate[i], results[0].estimate[i]) << k << " " << i;
      EXPECT_EQ(results[k].solve.Sigma()[i], results[0].solve.Sigma()[i]) << k << " " << i;
    }
    EXPECT_EQ(results[k].solve.point_count, results[0].solve.point_count);
    EXPECT_EQ(results[k].history.size(), results[0].history.size());
  }
}

TEST(Pipeline, SplitTestOfAConsistentFlightAgrees) {
  const auto spec = Spec(11u);
  const auto flight = MakeSyntheticFlight(spec);
  Extrinsics initial = spec.truth;
  initial.yaw_deg += 0.5;
  const CalibrationResult result = RunCalibrationOnClouds(flight.clouds, initial, FastOptions());
  ASSERT_TRUE(result.usable) << result.message;
  const SplitTest& t = result.split_test;
  ASSERT_TRUE(t.computed) << t.message;
  EXPECT_GT(t.points_first, 1000u);
  EXPECT_GT(t.points_second, 1000u);
  ASSERT_GE(t.worst_parameter, 0);
  for (int i = 0; i < 6; ++i) {
    // Compared where both halves determine it (the angles always, on this flight).
    const bool determined = result.solve.observability.parameters[i].determined;
    if (i < 3) {
      EXPECT_TRUE(std::isfinite(t.ratio(i))) << i;
    }
    if (!determined) {
      EXPECT_TRUE(std::isnan(t.ratio(i))) << i;
    }
    EXPECT_DOUBLE_EQ(t.difference(i), t.first_half(i) - t.second_half(i));
  }
  EXPECT_LE(t.worst_ratio, SplitTest::kAgreementLimit) << t.Summary();
  EXPECT_TRUE(t.Agrees());
  EXPECT_EQ(t.Summary().find("WARNING"), std::string::npos) << t.Summary();
  EXPECT_NE(result.BriefReport().find("repeatability"), std::string::npos);
}

// ... and one whose INS attitude jumps by 0.1 deg of roll halfway along every line does not.
TEST(Pipeline, SplitTestWarnsWhenTheHalvesDisagree) {
  const auto spec = Spec(11u);
  auto flight = MakeSyntheticFlight(spec);
  const Eigen::Quaterniond jump(Eigen::AngleAxisd(DegToRad(0.1), Eigen::Vector3d::UnitX()));
  for (LineCloud& cloud : flight.clouds) {
    const double half_s = 0.5 * cloud.line.DurationS();
    for (PosedPoint& p : cloud.points) {
      if (p.time_since_line_start_s >= half_s)
        p.local_from_body_rotation = p.local_from_body_rotation.quaternion() * jump;
    }
  }
  const CalibrationResult result = RunCalibrationOnClouds(flight.clouds, spec.truth, FastOptions());
  ASSERT_TRUE(result.usable) << result.message;
  const SplitTest& t = result.split_test;
  ASSERT_TRUE(t.computed) << t.message;
  EXPECT_GT(t.worst_ratio, SplitTest::kAgreementLimit) << t.Summary();
  EXPECT_FALSE(t.Agrees());
  // A roll about the body's x axis is, through the mounting, mostly a change of the angle
  // about the LiDAR's matching axis: the largest difference of the angles this flight
  // determines is the jump (yaw is not determined here, so its halves wander).
  double largest = 0;
  for (int i = 0; i < 3; ++i) {
    if (result.solve.observability.parameters[i].determined) {
      largest = std::max(largest, std::abs(t.difference(i)));
    }
  }
  EXPECT_NEAR(largest, 0.1, 0.03) << t.Summary() << "\n" << result.BriefReport();
  EXPECT_NE(t.Summary().find("WARNING"), std::string::npos) << t.Summary();
  // Off: not computed, not reported.
  PipelineOptions off = FastOptions();
  off.split_test = false;
  const CalibrationResult plain = RunCalibrationOnClouds(flight.clouds, spec.truth, off);
  EXPECT_FALSE(plain.split_test.computed);
  EXPECT_EQ(plain.BriefReport().find("repeatability"), std::string::npos);
}

TEST(Pipeline, CancelStopsTheRun) {
  const auto spec = Spec(14);
  const auto flight = MakeSyntheticFlight(spec);
  CountingObserver observer;
  observer.cancel_after = 1;
  EXPECT_THROW(RunCalibrationOnClouds(flight.clouds, spec.truth, FastOptions(), {}, &observer),
               Cancelled);
}

TEST(Pipeline, OneLineIsNotEnough) {
  const auto spec = Spec(15);
  auto flight = MakeSyntheticFlight(spec);
  flight.clouds.resize(1);
  const auto result = RunCalibrationOnClouds(flight.clouds, spec.truth, FastOptions());
  EXPECT_FALSE(result.usable);
  EXPECT_NE(result.message.find("two flight lines"), std::string::npos);
}

TEST(Pipeline, BeamGroupsReportFlightLinesOnly) {
  const auto spec = Spec(11u);
  const auto flight = MakeSyntheticFlight(spec);
  Extrinsics initial = spec.truth;
  initial.roll_deg -= 1.0;
  initial.yaw_deg += 1.0;
  PipelineOptions options = FastOptions();
  options.beam_groups = 4;
  options.beam_group_rounds = 0;  // the last round's planes are per beam group too
  options.max_outer_iterations = 2;
  const CalibrationResult result = RunCalibrationOnClouds(flight.clouds, initial, options);
  ASSERT_FALSE(result.history.empty()) << result.message;
  EXPECT_GT(result.history.front().planes_detected, 0u);
  ASSERT_EQ(result.lines.size(), flight.clouds.size());
  std::set<int> line_ids;
  for (const LineCloud& c : flight.clouds) line_ids.insert(c.line.id);
  for (std::size_t i = 0; i < result.lines.size(); ++i) {
    EXPECT_EQ(result.lines[i].id, flight.clouds[i].line.id);
  }
  ASSERT_FALSE(result.line_pairs.empty());
  for (const auto& pair : result.line_pairs) {
    EXPECT_TRUE(line_ids.count(pair.line_a)) << pair.line_a;
    EXPECT_TRUE(line_ids.count(pair.line_b)) << pair.line_b;
    EXPECT_LT(pair.line_a, pair.line_b);
    EXPECT_LT(pair.mean_after_m, pair.mean_before_m);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(result.estimate[i] - spec.truth[i]), 0.05) << Extrinsics::ParameterName(i);
  }
}

// A lever-arm change moves each line's points rigidly: refitted, the planes keep their points
// and shapes and follow them. A degree of roll blurs what the forward- and backward-looking
// beams see: the refit refuses.
TEST(RefitRoundPlanes, KeepsThePointsOfPlanesThatOnlyMoved) {
  const auto spec = Spec(21u);
  const auto flight = MakeSyntheticFlight(spec);
  const PipelineOptions options = FastOptions();
  const RoundPlanes detected = DetectRoundPlanes(flight.clouds, spec.truth, options, 1);
  ASSERT_FALSE(detected.beam_split);
  ASSERT_GT(detected.planes.size(), 4u);
  ASSERT_FALSE(detected.association.groups.empty());

  Extrinsics moved = spec.truth;
  moved.x_m += 0.05;
  moved.z_m -= 0.04;
  const std::optional<RoundPlanes> refit =
      RefitRoundPlanes(flight.clouds, detected, moved, options.refit_max_rms_growth_m);
  ASSERT_TRUE(refit.has_value());
  EXPECT_TRUE(refit->refitted);
  ASSERT_EQ(refit->planes.size(), detected.planes.size());
  double largest_move_m = 0.0;
  for (std::size_t k = 0; k < detected.planes.size(); ++k) {
    const DetectedPlane& a = detected.planes[k];
    const DetectedPlane& b = refit->planes[k];
    EXPECT_EQ(b.line_id, a.line_id);
    EXPECT_EQ(b.plane_index, a.plane_index);
    EXPECT_EQ(b.point_indices, a.point_indices);
    EXPECT_NEAR(b.rms_m, a.rms_m, 1e-3) << k;
    EXPECT_GT(std::abs(b.normal_in_local.dot(a.normal_in_local)), std::cos(0.1 * M_PI / 180)) << k;
    largest_move_m =
        std::max(largest_move_m, (b.centroid_in_local_m - a.centroid_in_local_m).norm());
  }
  EXPECT_GT(largest_move_m, 0.04);  // the planes did follow their points
  EXPECT_LT(largest_move_m, 0.07);  // by the lever-arm change (6.4 cm)
  EXPECT_EQ(refit->association.groups.size(), detected.association.groups.size());
  // A refit of a refit is measured against the detection's RMS, not the last refit's.
  const auto again =
      RefitRoundPlanes(flight.clouds, *refit, spec.truth, options.refit_max_rms_growth_m);
  ASSERT_TRUE(again.has_value());
  ASSERT_EQ(again->detected_rms_m.size(), detected.planes.size());
  for (std::size_t k = 0; k < detected.planes.size(); ++k) {
    EXPECT_EQ(refit->detected_rms_m[k], detected.planes[k].rms_m) << k;
    EXPECT_EQ(again->detected_rms_m[k], detected.planes[k].rms_m) << k;
  }
  EXPECT_THROW(RefitRoundPlanes(flight.clouds, detected, moved, -1.0), Error);

  // Refitted where they were found: the same planes.
  const auto same = RefitRoundPlanes(flight.clouds, detected, spec.truth, 1e-9);
  ASSERT_TRUE(same.has_value());
  for (std::size_t k = 0; k < detected.planes.size(); ++k) {
    EXPECT_NEAR(same->planes[k].offset_m, detected.planes[k].offset_m, 1e-9) << k;
  }

  Extrinsics tilted = spec.truth;
  tilted.roll_deg += 1.0;
  EXPECT_FALSE(RefitRoundPlanes(flight.clouds, detected, tilted, options.refit_max_rms_growth_m)
                   .has_value());
}

// The controller refits from the third round on, and gets what detecting every round gets.
TEST(Pipeline, RefittedRoundsAgreeWithDetectedOnes) {
  const auto spec = Spec(13u);
  const auto flight = MakeSyntheticFlight(spec);
  Extrinsics initial = spec.truth;
  initial.yaw_deg += 1.0;
  initial.x_m += 0.05;
  PipelineOptions options = FastOptions();
  options.max_outer_iterations = 4;
  options.outer_tolerance_sigma = 0;  // run the rounds out
  const CalibrationResult refit = RunCalibrationOnClouds(flight.clouds, initial, options);
  options.refit_max_rms_growth_m = 0;
  const CalibrationResult detect = RunCalibrationOnClouds(flight.clouds, initial, options);
  ASSERT_TRUE(refit.usable) << refit.message;
  ASSERT_TRUE(detect.usable) << detect.message;
  ASSERT_GE(refit.history.size(), 3u);
  EXPECT_FALSE(refit.history[0].planes_refitted);
  EXPECT_FALSE(refit.history[1].planes_refitted);
  EXPECT_TRUE(refit.history[2].planes_refitted);
  for (const OuterIteration& h : detect.history) EXPECT_FALSE(h.planes_refitted);
  const auto sigma = detect.solve.Sigma();
  for (int i = 0; i < 6; ++i) {
    EXPECT_LE(std::abs(refit.estimate[i] - detect.estimate[i]), sigma[i])
        << Extrinsics::ParameterName(i);
  }
}

// The first round's solve takes at most sampling.first_round_max_points_per_plane per plane.
TEST(Pipeline, FirstRoundTakesItsOwnPointCap) {
  const auto spec = Spec(13u);
  const auto flight = MakeSyntheticFlight(spec);
  PipelineOptions options = FastOptions();
  options.max_outer_iterations = 1;
  options.sampling.first_round_max_points_per_plane = 40;
  const CalibrationResult capped = RunCalibrationOnClouds(flight.clouds, spec.truth, options);
  options.sampling.first_round_max_points_per_plane = 0;  // = max_points_per_plane (300)
  const CalibrationResult full = RunCalibrationOnClouds(flight.clouds, spec.truth, options);
  ASSERT_EQ(capped.history.size(), 1u);
  ASSERT_EQ(full.history.size(), 1u);
  ASSERT_EQ(capped.history[0].planes_detected, full.history[0].planes_detected);
  EXPECT_LE(capped.history[0].points_used, 40 * capped.history[0].planes_detected);
  EXPECT_GT(full.history[0].points_used, 40 * full.history[0].planes_detected);
  options.sampling.first_round_max_points_per_plane = -1;
  EXPECT_THROW(options.Check(), Error);
}

// The turns' points on the groups, found through a grid over the boxes, are those of a search
// over every group: the same nearest group, ties to the lower index, points on box faces kept.
TEST(PointsOnGroups, GridSearchFindsWhatTheSearchOverAllGroupsFinds) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> across(-150.0, 150.0), up(-5.0, 40.0), size(1.0, 60.0);
  std::vector<Eigen::AlignedBox3d> boxes;
  std::vector<Eigen::Vector4d> planes;
  for (int g = 0; g < 60; ++g) {
    const Eigen::Vector3d lo(across(rng), across(rng), up(rng));
    boxes.emplace_back(lo, lo + Eigen::Vector3d(size(rng), size(rng), size(rng)));
    const Eigen::Vector3d n = Eigen::Vector3d(across(rng), across(rng), across(rng)).normalized();
    planes.emplace_back(n.x(), n.y(), n.z(), n.dot(boxes.back().center()));
  }
  boxes[7] = boxes[3];  // the same box and plane twice: the lower index wins
  planes[7] = planes[3];
  boxes[11].setEmpty();  // a group without points
  LineCloud cloud;
  for (int i = 0; i < 200000; ++i) {
    PosedPoint p;
    p.point_in_lidar_m =
        Eigen::Vector3f(static_cast<float>(across(rng) * 1.1),
                        static_cast<float>(across(rng) * 1.1), static_cast<float>(up(rng)));
    cloud.points.push_back(p);
  }
  for (int g : {0, 3, 20}) {  // points on a box's corner
    PosedPoint p;
    p.point_in_lidar_m = boxes[g].max().cast<float>();
    cloud.points.push_back(p);
  }
  const double max_distance_m = 3.0;
  const auto found = detail::PointsOnGroups(cloud, boxes, planes, Extrinsics{}, max_distance_m);
  std::vector<std::vector<std::uint32_t>> expected(planes.size());
  const Rigid3d identity = Extrinsics{}.ToBodyFromLidar();
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d x = GeoreferencePoint(cloud.points[i], identity);
    int best = -1;
    double best_distance = max_distance_m;
    for (std::size_t g = 0; g < planes.size(); ++g) {
      if (boxes[g].isEmpty() || !boxes[g].contains(x)) continue;
      const double d = std::abs(planes[g].head<3>().dot(x) - planes[g](3));
      if (d < best_distance) best_distance = d, best = static_cast<int>(g);
    }
    if (best >= 0)
      expected[static_cast<std::size_t>(best)].push_back(static_cast<std::uint32_t>(i));
  }
  std::size_t total = 0;
  for (const auto& e : expected) total += e.size();
  EXPECT_GT(total, 1000u);  // the case has points on planes to find
  EXPECT_TRUE(expected[7].empty());
  EXPECT_EQ(found, expected);
  // In chunks on threads (four chunks here), the same lists for any thread count.
  for (int threads : {1, 3}) {
    EXPECT_EQ(detail::PointsOnGroups(cloud, boxes, planes, Extrinsics{}, max_distance_m, threads),
              expected)
        << threads << " threads";
  }
  // Matched within a wider gate with their distances, then narrowed (TurnMatches::Within, as
  // a round reuses its time-offset scan's matches): the same lists as matching anew.
  detail::TurnMatches wide;
  wide.max_distance_m = 2.0 * max_distance_m;
  wide.distances_m.resize(1);
  wide.indices.push_back(detail::PointsOnGroups(cloud, boxes, planes, Extrinsics{},
                                                wide.max_distance_m, 2, &wide.distances_m[0]));
  ASSERT_EQ(wide.distances_m[0].size(), planes.size());
  std::size_t wide_total = 0;
  for (std::size_t g = 0; g < planes.size(); ++g) {
    ASSERT_EQ(wide.distances_m[0][g].size(), wide.indices[0][g].size());
    wide_total += wide.indices[0][g].size();
    for (std::size_t k = 0; k < wide.indices[0][g].size(); ++k) {
      const Eigen::Vector3d x = GeoreferencePoint(cloud.points[wide.indices[0][g][k]], identity);
      EXPECT_EQ(wide.distances_m[0][g][k], std::abs(planes[g].head<3>().dot(x) - planes[g](3)));
    }
  }
  EXPECT_GT(wide_total, total);  // the wider gate matches more
  EXPECT_EQ(wide.Within(max_distance_m).indices.at(0), expected);
  EXPECT_THROW(wide.Within(3.0 * max_distance_m), Error);
}

TEST(MakeSolverInput, IsTheSameForAnyThreadCountAndKeepsTheFirstPointPerSpacingCell) {
  const auto spec = Spec(5u);
  const auto flight = MakeSyntheticFlight(spec);
  const PipelineOptions options = FastOptions();
  const RoundPlanes round = DetectRoundPlanes(flight.clouds, spec.truth, options, 1);
  ASSERT_GE(round.association.groups.size(), 3u);
  SamplingOptions sampling = options.sampling;
  sampling.min_point_spacing_m = 0.5;
  sampling.max_points_per_plane = 0;  // every point the spacing keeps
  const SolverInput one = MakeSolverInput(flight.clouds, round.planes, round.association,
                                          spec.truth, sampling, round.FlightLineMap(), 1);
  ASSERT_GT(one.points.size(), 1000u);
  for (int threads : {2, 3}) {
    const SolverInput many = MakeSolverInput(flight.clouds, round.planes, round.association,
                                             spec.truth, sampling, round.FlightLineMap(), threads);
    ASSERT_EQ(many.points.size(), one.points.size()) << threads;
    for (std::size_t i = 0; i < one.points.size(); ++i) {
      const SolverPoint& a = many.points[i];
      const SolverPoint& b = one.points[i];
      ASSERT_TRUE(a.point_in_lidar_m == b.point_in_lidar_m && a.time_s == b.time_s &&
                  a.group == b.group && a.line_id == b.line_id &&
                  a.local_from_body_rotation == b.local_from_body_rotation)
          << threads << " threads, point " << i;
    }
    EXPECT_EQ(many.initial_planes, one.initial_planes) << threads;
  }
  // The spacing keeps, of each plane's points in their order, the first in each cell of
  // 0.5 m from the plane's centroid: the rule written out with a set, on the first group.
  const Rigid3d body_from_lidar = spec.truth.ToBodyFromLidar();
  std::vector<std::pair<int, double>> expected;  // line, time of each kept point
  for (const PlaneRef& r : round.association.groups[0].members) {
    const DetectedPlane* plane = nullptr;
    for (const DetectedPlane& p : round.planes) {
      if (p.line_id == r.line_id && p.plane_index == r.plane_index) plane = &p;
    }
    ASSERT_NE(plane, nullptr);
    const int line = round.FlightLineMap().empty()
                         ? r.line_id
                         : round.FlightLineMap()[static_cast<std::size_t>(r.line_id)];
    const LineCloud& cloud = detail::CloudOfLine(flight.clouds, line);
    std::set<std::array<std::int64_t, 3>> seen;
    for (std::uint32_t i : plane->point_indices) {
      const Eigen::Vector3d x =
          GeoreferencePoint(cloud.points[i], body_from_lidar) - plane->centroid_in_local_m;
      const std::array<std::int64_t, 3> cell = {static_cast<std::int64_t>(std::floor(x.x() / 0.5)),
                                                static_cast<std::int64_t>(std::floor(x.y() / 0.5)),
                                                static_cast<std::int64_t>(std::floor(x.z() / 0.5))};
      if (seen.insert(cell).second) {
        expected.emplace_back(
            line, cloud.line.begin_time_gps_sow + cloud.points[i].time_since_line_start_s);
      }
    }
  }
  std::vector<std::pair<int, double>> kept;
  for (const SolverPoint& p : one.points) {
    if (p.group == 0) kept.emplace_back(p.line_id, p.time_s);
  }
  EXPECT_GT(kept.size(), 50u);
  EXPECT_EQ(kept, expected);
}

TEST(PipelineOptions, AnOverrideOfTheTrajectoryPriorIsUsedInsteadOfTheManifests) {
  TrajectorySource stated;
  stated.position_error_sigma_m = 0.03;
  stated.position_error_correlation_time_s = 90.0;
  // Without overrides the manifest's values are the prior.
  PipelineOptions defaults;
  SetPipelineOverrides(&defaults, {{"planes.seed", "7"}});
  EXPECT_TRUE(defaults.trajectory_prior_from_manifest);
  PipelineOptions used = detail::WithTrajectoryQuality(stated, defaults);
  EXPECT_EQ(used.solver.trajectory_sigma_m, 0.03);
  EXPECT_EQ(used.solver.trajectory_correlation_time_s, 90.0);
  // An override of either key is the prior, whatever the manifest states.
  for (const std::string key :
       {"solver.trajectory_sigma_m", "solver.trajectory_correlation_time_s"}) {
    PipelineOptions asked;
    SetPipelineOverrides(&asked, {{key, "0.06"}});
    EXPECT_FALSE(asked.trajectory_prior_from_manifest) << key;
    used = detail::WithTrajectoryQuality(stated, asked);
    EXPECT_EQ(GetPipelineOption(used, key), GetPipelineOption(asked, key)) << key;
    EXPECT_TRUE(used.solver.trajectory_correction) << key;
  }
  // ... unless the overrides say otherwise themselves, in either order.
  PipelineOptions both;
  SetPipelineOverrides(
      &both, {{"trajectory_prior_from_manifest", "true"}, {"solver.trajectory_sigma_m", "0.06"}});
  EXPECT_TRUE(both.trajectory_prior_from_manifest);
  EXPECT_EQ(detail::WithTrajectoryQuality(stated, both).solver.trajectory_sigma_m, 0.03);
  // A stated error of 0 turns the correction off, unless the options keep their own prior.
  stated.position_error_sigma_m = 0.0;
  EXPECT_FALSE(detail::WithTrajectoryQuality(stated, defaults).solver.trajectory_correction);
  PipelineOptions kept;
  kept.trajectory_prior_from_manifest = false;
  EXPECT_TRUE(detail::WithTrajectoryQuality(stated, kept).solver.trajectory_correction);
}

// The solver weighs the points that share an INS record with the floor's noise per record, at
// the trajectory's record spacing; off with the option or without a trajectory.
TEST(PipelineOptions, TheRecordNoiseComesFromTheFloorsNoiseAndTheTrajectorysSpacing) {
  std::vector<NavRecord> records(201);
  for (std::size_t i = 0; i < records.size(); ++i) {
    records[i].time_gps_sow = 1000.0 + 0.005 * static_cast<double>(i);  // 200 Hz
    records[i].position.latitude_rad = 0.8;
    records[i].position.longitude_rad = 0.2 + 1e-8 * static_cast<double>(i);
    records[i].position.height_m = 100.0;
  }
  const Trajectory trajectory(records, "test");
  PipelineOptions options;
  EXPECT_TRUE(options.solver.record_noise_weighting);
  options.floor_noise.range_sigma_m = 0.012;
  options.floor_noise.ins_sigma_horizontal_m = 0.021;
  options.floor_noise.ins_sigma_vertical_m = 0.031;
  options.floor_noise.ins_sigma_roll_pitch_deg = 0.004;
  options.floor_noise.ins_sigma_heading_deg = 0.009;
  const RecordNoise noise = RecordNoiseOf(options.floor_noise, options.solver, &trajectory);
  EXPECT_NEAR(noise.record_spacing_s, 0.005, 1e-12);
  EXPECT_EQ(noise.range_sigma_m, 0.012);
  EXPECT_EQ(noise.horizontal_m, 0.021);
  EXPECT_EQ(noise.vertical_m, 0.031);
  EXPECT_EQ(noise.roll_pitch_deg, 0.004);
  EXPECT_EQ(noise.heading_deg, 0.009);
  EXPECT_FALSE(RecordNoiseOf(options.floor_noise, options.solver, nullptr).on());
  SetPipelineOption(&options, "solver.record_noise_weighting", "false");
  EXPECT_FALSE(RecordNoiseOf(options.floor_noise, options.solver, &trajectory).on());
}

TEST(PipelineOptions, RoundTripThroughYamlAndSet) {
  PipelineOptions options;
  SetPipelineOption(&options, "planes.distance_threshold_m", "0.05");
  SetPipelineOption(&options, "planes.method", "msac");
  SetPipelineOption(&options, "solver.loss", "cauchy");
  SetPipelineOption(&options, "solver.fixed.z_m", "true");
  SetPipelineOption(&options, "solver.prior.x_m.enabled", "yes");
  SetPipelineOption(&options, "solver.prior.x_m.sigma_m", "0.02");
  SetPipelineOption(&options, "max_outer_iterations", "3");
  SetPipelineOption(&options, "beam_groups", "2");
  SetPipelineOption(&options, "beam_group_rounds", "0");
  SetPipelineOption(&options, "outer_tolerance_sigma", "0.25");
  const std::string yaml = PipelineOptionsToYaml(options);
  const PipelineOptions back = PipelineOptionsFromYaml(yaml);
  for (const std::string& key : PipelineOptionKeys()) {
    EXPECT_EQ(GetPipelineOption(options, key), GetPipelineOption(back, key)) << key;
  }
  EXPECT_EQ(back.planes.method, SacMethod::kMsac);
  EXPECT_TRUE(back.solver.fixed[5]);
  EXPECT_DOUBLE_EQ(back.planes.distance_threshold_m, 0.05);
  EXPECT_EQ(back.beam_groups, 2);
  EXPECT_EQ(back.beam_group_rounds, 0);
  EXPECT_DOUBLE_EQ(back.outer_tolerance_sigma, 0.25);
  EXPECT_THROW(SetPipelineOption(&options, "planes.nonsense", "1"), Error);
  EXPECT_THROW(SetPipelineOption(&options, "planes.max_iterations", "many"), Error);
  EXPECT_THROW(PipelineOptionsFromYaml("planes: {distance_threshold_m: x}"), Error);
  PipelineOptions bad;
  bad.max_outer_iterations = 0;
  EXPECT_THROW(bad.Check(), Error);
  for (int groups : {0, 17}) {
    PipelineOptions wrong;
    wrong.beam_groups = groups;
    EXPECT_THROW(wrong.Check(), Error) << groups;
  }
  PipelineOptions negative;
  negative.outer_tolerance_sigma = -1;
  EXPECT_THROW(negative.Check(), Error);
}

}  // namespace
}  // namespace boresight

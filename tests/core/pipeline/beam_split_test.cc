// The beam split describes sub-clouds without copying points; these tests hold it to the
// straightforward split that copies every sub-cloud's points: same sub-clouds, same planes,
// same solver input and the same first-round estimate, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/lidar/velodyne_packet.h"
#include "core/pipeline/pipeline.h"
#include "core/util/error.h"
#include "tests/core/calibration/synthetic_flight.h"

namespace boresight {
namespace {

using testing::MakeSyntheticFlight;
using testing::RichSpec;

// Sub-clouds with their own copies of the points (ids 0, 1, ... in line order, then group
// order), and per sub-cloud point its index in the flight line's cloud.
struct CopiedSplit {
  std::vector<LineCloud> clouds;
  std::vector<int> flight_line_of;
  std::vector<int> beam_group_of;
  std::vector<std::vector<std::uint32_t>> source_index;
};

CopiedSplit SplitByCopying(const std::vector<LineCloud>& clouds, int groups) {
  int max_laser = 0;
  for (const LineCloud& c : clouds)
    for (const PosedPoint& p : c.points) max_laser = std::max<int>(max_laser, p.laser_id);
  const int lasers = max_laser + 1;
  std::vector<int> order(lasers);
  for (int i = 0; i < lasers; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [](int a, int b) {
    return DefaultVerticalAngleDeg(VelodyneModel::kVlp16, a) <
           DefaultVerticalAngleDeg(VelodyneModel::kVlp16, b);
  });
  std::vector<int> group_of_laser(lasers);
  for (int rank = 0; rank < lasers; ++rank) group_of_laser[order[rank]] = rank * groups / lasers;
  CopiedSplit split;
  for (const LineCloud& c : clouds) {
    std::vector<LineCloud> parts(groups);
    std::vector<std::vector<std::uint32_t>> sources(groups);
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const int g = group_of_laser[c.points[i].laser_id];
      parts[g].points.push_back(c.points[i]);
      sources[g].push_back(static_cast<std::uint32_t>(i));
    }
    for (int g = 0; g < groups; ++g) {
      if (parts[g].points.empty()) continue;
      parts[g].line = c.line;
      parts[g].line.id = static_cast<int>(split.clouds.size());
      parts[g].raw_point_count = parts[g].points.size();
      split.flight_line_of.push_back(c.line.id);
      split.beam_group_of.push_back(g);
      split.source_index.push_back(std::move(sources[g]));
      split.clouds.push_back(std::move(parts[g]));
    }
  }
  return split;
}

// One small flight for all tests (made once).
const testing::SyntheticFlightSpec& Spec() {
  static const testing::SyntheticFlightSpec spec = [] {
    auto s = RichSpec(21);
    s.azimuth_step_deg = 0.5;
    for (auto& line : s.lines) line.duration_s = 6.0;
    s.scan_rate_hz = 10;
    return s;
  }();
  return spec;
}
const std::vector<LineCloud>& Clouds() {
  static const std::vector<LineCloud> clouds = MakeSyntheticFlight(Spec()).clouds;
  return clouds;
}

PipelineOptions FirstRoundOnly() {
  PipelineOptions options;
  options.planes.max_planes = 12;
  options.planes.voxel_size_m = 0.3;
  options.sampling.max_points_per_plane = 300;
  options.max_outer_iterations = 1;
  options.beam_groups = 4;
  return options;
}

Extrinsics WrongStart(const Extrinsics& truth) {
  Extrinsics e = truth;
  e.roll_deg -= 1.0;
  e.pitch_deg += 0.5;
  e.yaw_deg += 1.5;
  e.y_m += 0.1;
  return e;
}

void ExpectSamePlane(const DetectedPlane& a, const DetectedPlane& b) {
  EXPECT_EQ(a.line_id, b.line_id);
  EXPECT_EQ(a.plane_index, b.plane_index);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(a.normal_in_local(k), b.normal_in_local(k));
    EXPECT_EQ(a.centroid_in_local_m(k), b.centroid_in_local_m(k));
    EXPECT_EQ(a.min_in_local_m(k), b.min_in_local_m(k));
    EXPECT_EQ(a.max_in_local_m(k), b.max_in_local_m(k));
  }
  EXPECT_EQ(a.offset_m, b.offset_m);
  EXPECT_EQ(a.rms_m, b.rms_m);
  EXPECT_EQ(a.extent_major_m, b.extent_major_m);
  EXPECT_EQ(a.extent_minor_m, b.extent_minor_m);
  EXPECT_EQ(a.point_indices, b.point_indices);
}

TEST(BeamSplit, DescribesTheCopiedSubClouds) {
  const auto& clouds = Clouds();
  const CopiedSplit copied = SplitByCopying(clouds, 4);
  const BeamSplit split = SplitByBeam(clouds, 4);
  ASSERT_EQ(split.size(), copied.clouds.size());
  EXPECT_GT(split.size(), clouds.size());  // several groups per line
  EXPECT_EQ(split.flight_line_of, copied.flight_line_of);
  EXPECT_EQ(split.beam_group_of, copied.beam_group_of);
  std::size_t total = 0;
  for (std::size_t k = 0; k < split.size(); ++k) {
    EXPECT_EQ(split.point_count[k], copied.clouds[k].points.size()) << k;
    EXPECT_EQ(clouds[split.cloud_of[k]].line.id, split.flight_line_of[k]);
    EXPECT_EQ(split.PointIndices(clouds, static_cast<int>(k)), copied.source_index[k]);
    total += split.point_count[k];
  }
  std::size_t points = 0;
  for (const LineCloud& c : clouds) points += c.points.size();
  EXPECT_EQ(total, points);
  EXPECT_THROW(split.PointIndices(clouds, -1), Error);
  EXPECT_THROW(split.PointIndices(clouds, static_cast<int>(split.size())), Error);
  std::vector<LineCloud> other = clouds;
  other.erase(other.begin());
  EXPECT_THROW(split.PointIndices(other, static_cast<int>(split.size()) - 1), Error);
}

TEST(BeamSplit, DetectsTheSamePlanesAsCopiedSubClouds) {
  const auto& spec = Spec();
  const auto& clouds = Clouds();
  const Extrinsics start = WrongStart(spec.truth);
  PlaneDetectionOptions options = FirstRoundOnly().planes;
  options.distance_threshold_m *= 4;
  options.max_rms_m *= 4;
  const CopiedSplit copied = SplitByCopying(clouds, 4);
  const BeamSplit split = SplitByBeam(clouds, 4);
  const auto expected = DetectPlanesInLines(copied.clouds, start, options);
  const auto got = DetectPlanesInBeamGroups(clouds, split, start, options);
  ASSERT_EQ(got.size(), expected.size());
  std::size_t planes = 0;
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].line_id, expected[k].line_id);
    EXPECT_EQ(got[k].input_points, expected[k].input_points);
    EXPECT_EQ(got[k].points_in_planes, expected[k].points_in_planes);
    ASSERT_EQ(got[k].planes.size(), expected[k].planes.size()) << k;
    for (std::size_t p = 0; p < got[k].planes.size(); ++p) {
      DetectedPlane mapped = expected[k].planes[p];
      for (std::uint32_t& i : mapped.point_indices) i = copied.source_index[k][i];
      ExpectSamePlane(got[k].planes[p], mapped);
      EXPECT_TRUE(std::is_sorted(got[k].planes[p].point_indices.begin(),
                                 got[k].planes[p].point_indices.end()));
      ++planes;
    }
  }
  EXPECT_GT(planes, 10u);
}

// The first round as the controller ran it on copied sub-clouds (planes' indices into the
// sub-clouds, solver points mapped to flight lines afterwards) against the controller now.
TEST(BeamSplit, FirstRoundIsBitIdenticalToCopiedSubClouds) {
  const auto& spec = Spec();
  const auto& clouds = Clouds();
  const Extrinsics start = WrongStart(spec.truth);
  const PipelineOptions defaults = FirstRoundOnly();
  const CopiedSplit copied = SplitByCopying(clouds, defaults.beam_groups);
  PlaneDetectionOptions detection = defaults.planes;
  detection.distance_threshold_m *= defaults.initial_detection_factor;
  detection.max_rms_m *= defaults.initial_detection_factor;
  AssociationOptions association = defaults.association;
  association.max_normal_angle_deg =
      std::min(45.0, association.max_normal_angle_deg * defaults.initial_association_factor);
  association.max_distance_m *= defaults.initial_association_factor;
  association.extent_margin_m *= defaults.initial_association_factor;
  const auto planes = AllPlanes(DetectPlanesInLines(copied.clouds, start, detection));
  for (bool count_flight_lines : {false, true}) {
    SCOPED_TRACE(count_flight_lines ? "groups count flight lines" : "groups count sub-clouds");
    PipelineOptions options = defaults;
    options.split_groups_count_flight_lines = count_flight_lines;
    const AssociationResult groups = AssociatePlanes(
        planes, association, {}, count_flight_lines ? copied.flight_line_of : std::vector<int>{});
    ASSERT_FALSE(groups.groups.empty());
    const SamplingOptions sampling = SamplingInRound(options.sampling, 0);  // as the controller
    SolverInput expected_input = MakeSolverInput(copied.clouds, planes, groups, start, sampling);
    for (SolverPoint& p : expected_input.points) {
      p.line_id = copied.flight_line_of.at(static_cast<std::size_t>(p.line_id));
    }

    const RoundPlanes round = DetectRoundPlanes(clouds, start, options, 0);
    ASSERT_TRUE(round.beam_split);
    ASSERT_EQ(round.planes.size(), planes.size());
    ASSERT_EQ(round.association.groups.size(), groups.groups.size());
    for (std::size_t g = 0; g < groups.groups.size(); ++g) {
      EXPECT_EQ(round.association.groups[g].members, groups.groups[g].members) << g;
      if (count_flight_lines) {
        EXPECT_GE(round.association.groups[g].FlightLineCount(round.split.flight_line_of), 2);
      }
    }
    const SolverInput input = MakeSolverInput(clouds, round.planes, round.association, start,
                                              sampling, round.FlightLineMap());
    ASSERT_EQ(input.points.size(), expected_input.points.size());
    for (std::size_t i = 0; i < input.points.size(); ++i) {
      const SolverPoint& a = input.points[i];
      const SolverPoint& b = expected_input.points[i];
      ASSERT_TRUE(a.point_in_lidar_m == b.point_in_lidar_m &&
                  a.local_from_body_rotation == b.local_from_body_rotation &&
                  a.local_from_body_translation_m == b.local_from_body_translation_m &&
                  a.group == b.group && a.line_id == b.line_id && a.time_s == b.time_s)
          << "solver point " << i;
    }
    ASSERT_EQ(input.initial_planes.size(), expected_input.initial_planes.size());
    for (std::size_t g = 0; g < input.initial_planes.size(); ++g) {
      EXPECT_TRUE(input.initial_planes[g] == expected_input.initial_planes[g]) << g;
    }

    SolverOptions solver = options.solver;
    solver.has_stabilizing_center = true;
    solver.stabilizing_center = start;
    HoldForFirstRound(&solver);  // as the controller's first round
    const SolverResult expected =
        SolveExtrinsics(expected_input.points, expected_input.initial_planes, start, solver);
    const CalibrationResult result = RunCalibrationOnClouds(clouds, start, options);
    ASSERT_EQ(result.history.size(), 1u) << result.message;
    EXPECT_EQ(result.history[0].planes_detected, planes.size());
    EXPECT_EQ(result.history[0].groups, groups.groups.size());
    EXPECT_EQ(result.solve.point_count, expected.point_count);
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(result.estimate[i], expected.estimate[i]) << Extrinsics::ParameterName(i);
    }
    std::set<int> line_ids;
    for (const LineCloud& c : clouds) line_ids.insert(c.line.id);
    ASSERT_FALSE(result.line_pairs.empty());
    for (const LinePairSeparation& s : result.line_pairs) {
      EXPECT_TRUE(line_ids.count(s.line_a) && line_ids.count(s.line_b));
    }
  }
}

// Whole lines (beam_groups 1) are untouched by the split.
TEST(BeamSplit, WholeLinesDetectPerLine) {
  const auto& spec = Spec();
  const auto& clouds = Clouds();
  PipelineOptions options = FirstRoundOnly();
  options.beam_groups = 1;
  const RoundPlanes round = DetectRoundPlanes(clouds, spec.truth, options, 0);
  EXPECT_FALSE(round.beam_split);
  EXPECT_TRUE(round.FlightLineMap().empty());
  EXPECT_TRUE(round.association_flight_line_of.empty());
  ASSERT_EQ(round.detections.size(), clouds.size());
  PlaneDetectionOptions detection = options.planes;
  detection.distance_threshold_m *= options.initial_detection_factor;
  detection.max_rms_m *= options.initial_detection_factor;
  const auto expected = AllPlanes(DetectPlanesInLines(clouds, spec.truth, detection));
  ASSERT_EQ(round.planes.size(), expected.size());
  for (std::size_t p = 0; p < expected.size(); ++p) ExpectSamePlane(round.planes[p], expected[p]);
}

}  // namespace
}  // namespace boresight

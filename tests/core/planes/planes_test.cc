#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "core/planes/plane_association.h"
#include "core/planes/plane_detection.h"
#include "core/util/error.h"

namespace boresight {
namespace {

// Two flat roofs at the same height 10 m apart, a wall and a sloped face, with noise.
std::vector<Eigen::Vector3d> MakeScene(unsigned seed, const Eigen::Vector3d& shift) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<Eigen::Vector3d> points;
  auto patch = [&](const Eigen::Vector3d& corner, const Eigen::Vector3d& a,
                   const Eigen::Vector3d& b, int n) {
    const Eigen::Vector3d normal = a.cross(b).normalized();
    for (int i = 0; i < n; ++i)
      points.push_back(corner + u(rng) * a + u(rng) * b + noise(rng) * normal + shift);
  };
  patch({0, 0, 10}, {8, 0, 0}, {0, 8, 0}, 1500);   // roof A
  patch({18, 0, 10}, {8, 0, 0}, {0, 8, 0}, 1500);  // roof B: same plane, 10 m away
  patch({0, -5, 0}, {26, 0, 0}, {0, 0, 8}, 2000);  // wall y = -5
  patch({0, 12, 0}, {26, 0, 0}, {0, 6, 6}, 2000);  // 45 deg slope
  return points;
}

TEST(PlaneDetection, SplitsDisconnectedPiecesAndIsDeterministic) {
  const auto points = MakeScene(1, Eigen::Vector3d::Zero());
  PlaneDetectionOptions options;
  options.voxel_size_m = 0.0;
  const PlaneDetectionResult a = DetectPlanes(points, 3, options);
  ASSERT_EQ(a.planes.size(), 4u) << a.BriefReport();
  int horizontal = 0;
  for (const DetectedPlane& p : a.planes) {
    EXPECT_EQ(p.line_id, 3);
    EXPECT_LT(p.rms_m, 0.02);
    if (std::abs(p.normal_in_local.z()) > 0.99) {
      ++horizontal;
      EXPECT_NEAR(p.offset_m, 10.0, 0.01);
      EXPECT_GT(p.extent_minor_m, 7.5);  // an 8 m square (principal axes may be diagonal)
      EXPECT_LT(p.extent_major_m, 11.5);
    }
  }
  EXPECT_EQ(horizontal, 2);
  const PlaneDetectionResult b = DetectPlanes(points, 3, options);
  ASSERT_EQ(b.planes.size(), a.planes.size());
  for (std::size_t i = 0; i < a.planes.size(); ++i) {
    EXPECT_EQ(a.planes[i].point_indices, b.planes[i].point_indices);
    EXPECT_EQ(a.planes[i].offset_m, b.planes[i].offset_m);
  }
}

TEST(PlaneDetection, EveryMethodFindsTheWall) {
  const auto points = MakeScene(2, Eigen::Vector3d::Zero());
  for (const char* name : {"RANSAC", "lmeds", "MSAC", "RRANSAC", "RMSAC", "MLESAC", "PROSAC"}) {
    PlaneDetectionOptions options;
    options.method = SacMethodFromString(name);
    options.max_planes = 6;
    // LMedS breaks down below 50 % inliers: give it a scene where the wall is the majority.
    std::vector<Eigen::Vector3d> input = points;
    if (options.method == SacMethod::kLmeds) {
      input.assign(points.begin(), points.begin() + 1500);                      // roof A
      input.insert(input.end(), points.begin() + 3000, points.begin() + 5000);  // the wall
    }
    const PlaneDetectionResult r = DetectPlanes(input, 0, options);
    bool wall = false;
    for (const DetectedPlane& p : r.planes) wall = wall || std::abs(p.normal_in_local.y()) > 0.99;
    EXPECT_TRUE(wall) << name << "\n" << r.BriefReport();
  }
  EXPECT_THROW(SacMethodFromString("hough"), Error);
  PlaneDetectionOptions bad;
  bad.distance_threshold_m = 0;
  EXPECT_THROW(bad.Check(), Error);
}

std::vector<DetectedPlane> TwoLines() {
  PlaneDetectionOptions options;
  auto a = DetectPlanes(MakeScene(3, Eigen::Vector3d::Zero()), 0, options).planes;
  auto b = DetectPlanes(MakeScene(4, Eigen::Vector3d(0.05, 0.0, 0.03)), 1, options).planes;
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Records the fractions DetectPlanes reports, one per model fit.
class FractionRecorder : public ProgressSink {
 public:
  void Update(const std::string&, double fraction) override { fractions.push_back(fraction); }
  std::vector<double> fractions;
};

TEST(PlaneDetection, FitsThatGiveNoPlaneEndTheLineEarlyWithMovingProgress) {
  // 30 horizontal layers 10 m apart, each a grid of points 1 m apart: every fit finds a layer
  // (400 inliers) whose points are all farther apart than the cluster tolerance, so no fit
  // gives a plane. Without the limit the fits go on (22 here); with it, 12 in a row end it.
  std::vector<Eigen::Vector3d> points;
  for (int layer = 0; layer < 30; ++layer) {
    for (int i = 0; i < 20; ++i) {
      for (int j = 0; j < 20; ++j) points.emplace_back(i * 1.0, j * 1.0, layer * 10.0);
    }
  }
  PlaneDetectionOptions options;
  options.voxel_size_m = 0;
  options.stop_fraction = 0;
  options.consensus_cell_m = 0;  // the whole-line consensus, which this limit bounds
  ASSERT_EQ(options.max_failed_attempts, 12);
  FractionRecorder progress;
  const PlaneDetectionResult result = DetectPlanes(points, 0, options, &progress);
  EXPECT_TRUE(result.planes.empty());
  EXPECT_EQ(progress.fractions.size(), 12u);
  for (std::size_t k = 1; k < progress.fractions.size(); ++k) {
    EXPECT_GT(progress.fractions[k], progress.fractions[k - 1]) << "fit " << k;
  }
  options.max_failed_attempts = 100;
  FractionRecorder unlimited;
  DetectPlanes(points, 0, options, &unlimited);
  EXPECT_GT(unlimited.fractions.size(), 12u);
}

// Local consensus: the fullest cells hold no plane (the layers above), a plane beside them is
// still found, and each cell that gives none is drawn at most kCellMaxFailedFits times.
TEST(PlaneDetection, CellsWithoutPlanesAreDroppedAndThePlaneBesideThemIsFound) {
  std::vector<Eigen::Vector3d> points;
  for (int layer = 0; layer < 30; ++layer) {
    for (int i = 0; i < 20; ++i) {
      for (int j = 0; j < 20; ++j) points.emplace_back(i * 1.0, j * 1.0, layer * 10.0);
    }
  }
  const std::size_t layered = points.size();
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int i = 0; i < 100; ++i) {  // a 19.8 m x 9.8 m rectangle of points 0.2 m apart
    for (int j = 0; j < 50; ++j) points.emplace_back(40.0 + 0.2 * i, 0.2 * j, 3.0 + noise(rng));
  }
  PlaneDetectionOptions options;
  options.voxel_size_m = 0;
  options.stop_fraction = 0;
  ASSERT_EQ(options.consensus_cell_m, 10.0);  // the layers cover at most 3 x 3 cells
  FractionRecorder progress;
  const PlaneDetectionResult result = DetectPlanes(points, 0, options, &progress);
  ASSERT_EQ(result.planes.size(), 1u) << result.BriefReport();
  const DetectedPlane& plane = result.planes[0];
  EXPECT_EQ(plane.point_indices.size(), points.size() - layered);
  EXPECT_EQ(plane.point_indices.front(), layered);
  EXPECT_NEAR(plane.offset_m, 3.0, 0.002);
  EXPECT_NEAR(plane.extent_major_m, 19.8, 0.05);
  EXPECT_NEAR(plane.extent_minor_m, 9.8, 0.05);
  // Fits: at most kCellMaxFailedFits per layered cell, one for the plane, one that finds no
  // cell left (not one per layer).
  EXPECT_LE(progress.fractions.size(), 9u * kCellMaxFailedFits + 2);
}

// A model drawn in one cell takes its inliers from every cell the plane crosses, and only
// those: a tilted 60 m x 60 m face over 36 cells (the inliers are selected in the cells its
// slab reaches) is one plane of all its points; a parallel face 1 m above it, in the same
// cells, is another.
TEST(PlaneDetection, AModelTakesItsInliersFromEveryCellThePlaneCrosses) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3d> points;
  for (int layer = 0; layer < 2; ++layer) {
    for (int i = 0; i < 150; ++i) {
      for (int j = 0; j < 150; ++j) {
        const double x = 0.4 * i, y = 0.4 * j;
        points.emplace_back(x, y, 0.25 * x - 0.1 * y + layer * 1.0 + noise(rng));
      }
    }
  }
  PlaneDetectionOptions options;
  options.voxel_size_m = 0;
  ASSERT_EQ(options.consensus_cell_m, 10.0);
  const PlaneDetectionResult result = DetectPlanes(points, 0, options);
  ASSERT_EQ(result.planes.size(), 2u) << result.BriefReport();
  const std::size_t per_face = 150 * 150;
  for (const DetectedPlane& plane : result.planes) {
    EXPECT_GE(plane.point_indices.size(), per_face * 999 / 1000);
    // All from one face: indices below per_face are the lower face's.
    const bool lower = plane.point_indices.front() < per_face;
    EXPECT_EQ(plane.point_indices.back() < per_face, lower);
    EXPECT_GT(plane.extent_minor_m, 55.0);  // the whole face (its principal axes may be diagonal)
  }
}

TEST(PlaneAssociation, MatchesEachPlaneWithItsCounterpartOnly) {
  const auto planes = TwoLines();
  ASSERT_EQ(planes.size(), 8u);
  const AssociationResult r = AssociatePlanes(planes, AssociationOptions());
  ASSERT_EQ(r.groups.size(), 4u) << r.BriefReport();
  for (const PlaneGroup& g : r.groups) {
    ASSERT_EQ(g.members.size(), 2u);
    EXPECT_EQ(g.LineCount(), 2);
  }
  EXPECT_TRUE(r.dropped.empty());
}

TEST(PlaneAssociation, ManualDecisionsTakePrecedence) {
  const auto planes = TwoLines();
  const AssociationResult automatic = AssociatePlanes(planes, AssociationOptions());
  ASSERT_EQ(automatic.groups.size(), 4u);
  ManualAssociations manual;
  manual.excluded.push_back(automatic.groups[0].members[0]);
  manual.splits.push_back(automatic.groups[1].members);
  const AssociationResult r = AssociatePlanes(planes, AssociationOptions(), manual);
  EXPECT_EQ(r.groups.size(), 2u) << r.BriefReport();
  EXPECT_EQ(r.dropped.size(), 4u);
  // A manual group of planes that would never match automatically.
  ManualAssociations forced;
  forced.groups.push_back({automatic.groups[2].members[0], automatic.groups[3].members[1]});
  const AssociationResult f = AssociatePlanes(planes, AssociationOptions(), forced);
  bool found = false;
  for (const PlaneGroup& g : f.groups) found = found || (g.manual && g.members.size() == 2);
  EXPECT_TRUE(found) << f.BriefReport();
  ManualAssociations wrong;
  wrong.excluded.push_back({7, 0});
  EXPECT_THROW(AssociatePlanes(planes, AssociationOptions(), wrong), Error);
}

TEST(PlaneAssociation, TranslatesManualReferencesToRedetectedPlanes) {
  const auto planes = TwoLines();
  std::vector<DetectedPlane> renumbered = planes;
  std::reverse(renumbered.begin(), renumbered.end());
  for (std::size_t i = 0; i < renumbered.size(); ++i)
    renumbered[i].plane_index = 100 + static_cast<int>(i);
  ManualAssociations manual;
  manual.excluded.push_back({planes[0].line_id, planes[0].plane_index});
  const ManualAssociations t = TranslateManualAssociations(manual, planes, renumbered);
  ASSERT_EQ(t.excluded.size(), 1u);
  EXPECT_EQ(t.excluded[0].line_id, planes[0].line_id);
  EXPECT_EQ(t.excluded[0].plane_index, 100 + static_cast<int>(renumbered.size()) - 1);
}

// Line ids 0 and 1 are two beam groups of flight line 0; line id 2 is flight line 1, which
// sees one of the planes only.
TEST(PlaneAssociation, AGroupNeedsPlanesOfTwoFlightLines) {
  PlaneDetectionOptions options;
  std::vector<DetectedPlane> planes = TwoLines();
  const std::vector<DetectedPlane> third =
      DetectPlanes(MakeScene(5, Eigen::Vector3d(-0.03, 0.04, 0.0)), 2, options).planes;
  ASSERT_FALSE(third.empty());
  // Without a flight line of their own, beam groups of one flight line make groups.
  const AssociationResult by_line_id = AssociatePlanes(planes, AssociationOptions());
  ASSERT_EQ(by_line_id.groups.size(), 4u) << by_line_id.BriefReport();
  const std::vector<int> one_flight_line = {0, 0};
  const AssociationResult alone =
      AssociatePlanes(planes, AssociationOptions(), {}, one_flight_line);
  EXPECT_TRUE(alone.groups.empty()) << alone.BriefReport();
  EXPECT_EQ(alone.dropped.size(), planes.size());

  planes.push_back(third.front());
  const std::vector<int> flight_line_of = {0, 0, 1};
  const AssociationResult r = AssociatePlanes(planes, AssociationOptions(), {}, flight_line_of);
  ASSERT_EQ(r.groups.size(), 1u) << r.BriefReport();
  const PlaneGroup& g = r.groups[0];
  // The two beam groups' planes are linked, and the other flight line's plane joins them.
  ASSERT_EQ(g.members.size(), 3u) << r.BriefReport();
  EXPECT_EQ(g.members[0].line_id, 0);
  EXPECT_EQ(g.members[1].line_id, 1);
  EXPECT_EQ(g.members[2].line_id, 2);
  EXPECT_EQ(g.LineCount(), 3);
  EXPECT_EQ(g.FlightLineCount(flight_line_of), 2);
  EXPECT_EQ(r.dropped.size(), planes.size() - 3);
  // A plane whose line id has no flight line is a caller's mistake, reported.
  EXPECT_THROW(AssociatePlanes(planes, AssociationOptions(), {}, one_flight_line), Error);
}

}  // namespace
}  // namespace boresight

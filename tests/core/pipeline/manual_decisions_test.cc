// The manual decisions: editing keeps them consistent; MatchPlane finds, among the planes of whole
// lines, the one that covers a beam group's plane (the footprint of a user's decision), and none
// when no plane covers it.

#include "core/pipeline/manual_decisions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace boresight {
namespace {

// A flat roof at z = 10 (x, y in [0, 10]) and a wall at x = 20 (y in [0, 10], z in [0, 8]),
// points every 0.5 m; every point posed at the identity, so the extrinsics (zero) leave it put.
LineCloud RoofAndWall(std::vector<std::uint32_t>* roof, std::vector<std::uint32_t>* wall) {
  LineCloud cloud;
  cloud.line.id = 3;
  auto add = [&](double x, double y, double z, std::vector<std::uint32_t>* indices) {
    PosedPoint p;
    p.point_in_lidar_m = Eigen::Vector3f(x, y, z);
    indices->push_back(static_cast<std::uint32_t>(cloud.points.size()));
    cloud.points.push_back(p);
  };
  for (double x = 0; x <= 10; x += 0.5) {
    for (double y = 0; y <= 10; y += 0.5) add(x, y, 10.0, roof);
  }
  for (double y = 0; y <= 10; y += 0.5) {
    for (double z = 0; z <= 8; z += 0.5) add(20.0, y, z, wall);
  }
  return cloud;
}

DetectedPlane Plane(int line_id, int index, const Eigen::Vector3d& normal, double offset,
                    const Eigen::Vector3d& low, const Eigen::Vector3d& high) {
  DetectedPlane p;
  p.line_id = line_id;
  p.plane_index = index;
  p.normal_in_local = normal;
  p.offset_m = offset;
  p.min_in_local_m = low;
  p.max_in_local_m = high;
  p.centroid_in_local_m = 0.5 * (low + high);
  return p;
}

TEST(PlaneMatchingTest, FindsTheWholeLinePlaneThatCoversTheFootprint) {
  std::vector<std::uint32_t> roof, wall;
  const LineCloud cloud = RoofAndWall(&roof, &wall);
  const Extrinsics identity;
  // Whole-line planes: line 3's wall and roof, and line 4's roof (another flight line).
  const std::vector<DetectedPlane> whole = {
      Plane(3, 0, Eigen::Vector3d::UnitX(), 20.0, {20, 0, 0}, {20, 10, 8}),
      Plane(4, 0, Eigen::Vector3d::UnitZ(), 10.0, {0, 0, 10}, {10, 10, 10}),
      Plane(3, 1, Eigen::Vector3d::UnitZ(), 10.0, {0, 0, 10}, {10, 10, 10}),
  };
  // A beam group's plane: a quarter of the roof (every other point of one corner).
  PlaneFootprint footprint;
  footprint.flight_line = 3;
  footprint.plane =
      Plane(7, 2, Eigen::Vector3d(0.01, 0, 1).normalized(), 10.0, {0, 0, 10}, {5, 5, 10});
  for (std::uint32_t i : roof) {
    const Eigen::Vector3f& x = cloud.points[i].point_in_lidar_m;
    if (x.x() <= 5 && x.y() <= 5 && i % 2 == 0) footprint.plane.point_indices.push_back(i);
  }
  ASSERT_GT(footprint.plane.point_indices.size(), 30u);
  EXPECT_EQ(MatchPlane(footprint, cloud, identity, whole), 2);  // line 3's roof, not line 4's

  // The wall's footprint matches the wall.
  PlaneFootprint wall_footprint{
      3, Plane(8, 0, Eigen::Vector3d::UnitX(), 20.0, {20, 0, 0}, {20, 10, 8})};
  wall_footprint.plane.point_indices = wall;
  EXPECT_EQ(MatchPlane(wall_footprint, cloud, identity, whole), 0);

  // No whole-line roof of line 3 (only line 4's): nothing covers the roof's footprint.
  const std::vector<DetectedPlane> without_roof = {whole[0], whole[1]};
  EXPECT_EQ(MatchPlane(footprint, cloud, identity, without_roof), -1);

  // A roof detected 1 m higher (other points): not within the distance, so no match.
  std::vector<DetectedPlane> shifted = whole;
  shifted[2].offset_m = 11.0;
  shifted[2].min_in_local_m.z() = shifted[2].max_in_local_m.z() = 11.0;
  EXPECT_EQ(MatchPlane(footprint, cloud, identity, shifted), -1);

  // A roof covering only a corner of the footprint (less than half of its points): no match.
  std::vector<DetectedPlane> corner = whole;
  corner[2].max_in_local_m = Eigen::Vector3d(1.5, 1.5, 10);
  EXPECT_EQ(MatchPlane(footprint, cloud, identity, corner), -1);
}

PlaneRef P(int line, int plane) { return PlaneRef{line, plane}; }

TEST(ManualDecisions, AddingToAGroupFoldsTheMembersManualGroups) {
  ManualAssociations m;
  m.groups = {{P(0, 1), P(1, 1)}, {P(2, 5), P(3, 5)}, {P(4, 0), P(5, 0)}};
  m.excluded = {P(2, 2)};
  // Plane (2, 2) joins the group {(0, 1), (1, 1), (2, 5)}: it is no longer excluded, and the
  // manual groups of (0, 1) and (2, 5) fold into the new one; the unrelated group stays.
  AddPlaneToGroup(&m, P(2, 2), {P(0, 1), P(1, 1), P(2, 5)});
  EXPECT_TRUE(m.excluded.empty());
  ASSERT_EQ(m.groups.size(), 2u);
  EXPECT_EQ(m.groups[0], (std::vector<PlaneRef>{P(4, 0), P(5, 0)}));
  EXPECT_EQ(m.groups[1], (std::vector<PlaneRef>{P(0, 1), P(1, 1), P(2, 2), P(2, 5)}));
}

TEST(ManualDecisions, GroupingTakesPlanesOutOfTheirGroups) {
  ManualAssociations m;
  m.groups = {{P(0, 1), P(1, 1)}, {P(0, 2), P(1, 2), P(2, 2)}};
  GroupPlanes(&m, {P(1, 1), P(2, 2), P(1, 1)});
  // (0, 1) is left alone in its group, which is dropped; the duplicate is ignored.
  ASSERT_EQ(m.groups.size(), 2u);
  EXPECT_EQ(m.groups[0], (std::vector<PlaneRef>{P(0, 2), P(1, 2)}));
  EXPECT_EQ(m.groups[1], (std::vector<PlaneRef>{P(1, 1), P(2, 2)}));
  GroupPlanes(&m, {P(3, 3)});  // one plane is no group
  EXPECT_EQ(m.groups.size(), 2u);
}

TEST(ManualDecisions, SplittingAndExcludingKeepTheDecisionsConsistent) {
  ManualAssociations m;
  m.groups = {{P(0, 1), P(1, 1)}, {P(0, 2), P(1, 2)}};
  SplitPlanes(&m, {P(1, 1), P(0, 1)});
  ASSERT_EQ(m.groups.size(), 1u);
  EXPECT_EQ(m.groups[0], (std::vector<PlaneRef>{P(0, 2), P(1, 2)}));
  ASSERT_EQ(m.splits.size(), 1u);
  EXPECT_EQ(m.splits[0], (std::vector<PlaneRef>{P(0, 1), P(1, 1)}));
  ExcludePlane(&m, P(1, 2));
  ExcludePlane(&m, P(1, 2));      // twice is once
  EXPECT_TRUE(m.groups.empty());  // (0, 2) alone: no group
  EXPECT_EQ(m.excluded, (std::vector<PlaneRef>{P(1, 2)}));
  // The association honours them: the excluded plane is dropped.
  std::vector<DetectedPlane> planes(2);
  for (int line = 0; line < 2; ++line) {
    DetectedPlane& p = planes[static_cast<std::size_t>(line)];
    p.line_id = line;
    p.plane_index = 2;
    p.normal_in_local = Eigen::Vector3d::UnitZ();
    p.offset_m = 10.0;
    p.centroid_in_local_m = Eigen::Vector3d(0, 0, 10);
    p.min_in_local_m = Eigen::Vector3d(-5, -5, 10);
    p.max_in_local_m = Eigen::Vector3d(5, 5, 10);
    p.point_indices = {0, 1, 2};
  }
  // (Only the exclusion: the other references name planes this list does not hold.)
  ManualAssociations exclusion;
  exclusion.excluded = m.excluded;
  EXPECT_EQ(AssociatePlanes(planes, AssociationOptions{}, {}).groups.size(), 1u);
  const AssociationResult a = AssociatePlanes(planes, AssociationOptions{}, exclusion);
  EXPECT_TRUE(a.groups.empty());
  EXPECT_NE(std::find(a.dropped.begin(), a.dropped.end(), P(1, 2)), a.dropped.end());
}

}  // namespace
}  // namespace boresight

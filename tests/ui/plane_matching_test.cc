// MatchPlane finds, among the planes of whole lines, the one that covers a beam group's plane
// (the footprint of a user's decision), and none when no plane covers it.

#include "ui/model/plane_matching.h"

#include <gtest/gtest.h>

#include <cmath>

namespace boresight::ui {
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

}  // namespace
}  // namespace boresight::ui

// The profile's slice on a hand-made cloud with points on both sides of its boundaries.

#include "core/qa/profile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/util/error.h"
#include "tests/core/qa/qa_test_clouds.h"

namespace boresight {
namespace {

using testing::MakeCloud;

// A section 8 m long at 30 deg from east, 2 m wide. Each line has points at along-track
// distances {-0.002, 0.002, 1.5, 4.5, 7.998, 8.002} and across-track offsets {-1.002, -0.998,
// 0, 0.998, 1.002}: exactly 4 x 3 = 12 per line are in the slice. Line 0 lies at 10.00 m,
// line 1 at 10.05 m.
TEST(ProfileTest, SliceHoldsExactlyThePointsWithinTheWidth) {
  ProfileSection section;
  section.a_m = Eigen::Vector2d(100.0, -50.0);
  const Eigen::Vector2d u(std::cos(M_PI / 6), std::sin(M_PI / 6));
  const Eigen::Vector2d n(-u.y(), u.x());
  section.b_m = section.a_m + 8.0 * u;
  section.width_m = 2.0;
  const double alongs[] = {-0.002, 0.002, 1.5, 4.5, 7.998, 8.002};
  const double acrosses[] = {-1.002, -0.998, 0.0, 0.998, 1.002};
  std::vector<Eigen::Vector3d> line0, line1;
  std::multiset<std::pair<int, int>> expected;  // (along mm, across mm) inside
  for (double along : alongs) {
    for (double across : acrosses) {
      const Eigen::Vector2d p = section.a_m + along * u + across * n;
      line0.emplace_back(p.x(), p.y(), 10.0);
      line1.emplace_back(p.x(), p.y(), 10.05);
      if (along >= 0 && along <= 8 && std::abs(across) <= 1.0) {
        expected.insert({static_cast<int>(std::lround(along * 1000)),
                         static_cast<int>(std::lround(across * 1000))});
      }
    }
  }
  ASSERT_EQ(expected.size(), 12u);
  const std::vector<LineCloud> clouds = {MakeCloud(0, line0), MakeCloud(3, line1)};
  ProfileOptions options;
  options.bin_m = 2.0;
  options.min_points_per_bin = 1;
  const Profile profile = ExtractProfile(clouds, Rigid3d::Identity(), section, options);

  EXPECT_EQ(profile.points_in_slice, 24u);
  ASSERT_EQ(profile.points.size(), 24u);
  std::multiset<std::pair<int, int>> got0, got1;
  for (const ProfilePoint& p : profile.points) {
    const auto key = std::make_pair(static_cast<int>(std::lround(p.along_m * 1000)),
                                    static_cast<int>(std::lround(p.across_m * 1000)));
    if (p.line_id == 0) {
      got0.insert(key);
      EXPECT_NEAR(p.height_m, 10.0, 1e-5);
    } else {
      EXPECT_EQ(p.line_id, 3);
      got1.insert(key);
      EXPECT_NEAR(p.height_m, 10.05, 1e-5);
    }
  }
  EXPECT_EQ(got0, expected);
  EXPECT_EQ(got1, expected);
  EXPECT_EQ(profile.line_ids, (std::vector<int>{0, 3}));

  // Bins of 2 m: points at 0.002 and 1.5 (bin 0), 4.5 (bin 2), 7.998 (bin 3); bin 1 is empty.
  ASSERT_EQ(profile.bins.size(), 3u);
  EXPECT_NEAR(profile.bins[0].along_m, 1.0, 1e-12);
  EXPECT_NEAR(profile.bins[1].along_m, 5.0, 1e-12);
  EXPECT_NEAR(profile.bins[2].along_m, 7.0, 1e-12);
  for (const ProfileBinDifference& b : profile.bins) {
    EXPECT_EQ(b.line_a, 0);
    EXPECT_EQ(b.line_b, 3);
    EXPECT_NEAR(b.dz_m, 0.05, 1e-5);
  }
  ASSERT_EQ(profile.pairs.size(), 1u);
  EXPECT_EQ(profile.pairs[0].bins, 3u);
  EXPECT_NEAR(profile.pairs[0].median_dz_m, 0.05, 1e-5);

  // Thinned for drawing: every other point, the count in the slice unchanged.
  options.max_points = 12;
  const Profile thinned = ExtractProfile(clouds, Rigid3d::Identity(), section, options);
  EXPECT_EQ(thinned.points_in_slice, 24u);
  EXPECT_EQ(thinned.points.size(), 12u);
}

TEST(ProfileTest, ExtrinsicsMoveThePointsAndBadSectionsAreRefused) {
  ProfileSection section;
  section.a_m = Eigen::Vector2d(0, 0);
  section.b_m = Eigen::Vector2d(10, 0);
  section.width_m = 1.0;
  const std::vector<LineCloud> clouds = {
      MakeCloud(0, {Eigen::Vector3d(5, 0.4, 2), Eigen::Vector3d(5, -0.4, 2)})};
  EXPECT_EQ(ExtractProfile(clouds, Rigid3d::Identity(), section, {}).points_in_slice, 2u);
  Rigid3d lever;  // 0.2 m to the left (north): one point leaves the slice
  lever.translation = Eigen::Vector3d(0, 0.2, 0.3);
  const Profile moved = ExtractProfile(clouds, lever, section, {});
  ASSERT_EQ(moved.points_in_slice, 1u);
  EXPECT_NEAR(moved.points[0].across_m, -0.2, 1e-6);
  EXPECT_NEAR(moved.points[0].height_m, 2.3, 1e-6);

  // A section across 2000 km: wider bins, not millions of them; the points are still found.
  ProfileSection long_section = section;
  long_section.a_m = Eigen::Vector2d(-1e6, 0);
  long_section.b_m = Eigen::Vector2d(1e6, 0);
  const Profile long_profile =
      ExtractProfile(clouds, Rigid3d::Identity(), long_section, ProfileOptions());
  EXPECT_EQ(long_profile.points_in_slice, 2u);
  EXPECT_NEAR(long_profile.points[0].along_m, 1e6 + 5, 1.0);

  ProfileSection degenerate = section;
  degenerate.b_m = degenerate.a_m;
  EXPECT_FALSE(degenerate.Valid());
  EXPECT_THROW(ExtractProfile(clouds, Rigid3d::Identity(), degenerate, {}), Error);
  ProfileSection wide = section;
  wide.width_m = std::nan("");
  EXPECT_THROW(ExtractProfile(clouds, Rigid3d::Identity(), wide, {}), Error);
}

}  // namespace
}  // namespace boresight

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "core/sim/random.h"
#include "core/sim/ray_caster.h"
#include "core/sim/scene.h"
#include "core/util/error.h"

namespace boresight {
namespace {

// Reference: the nearest hit by testing every triangle.
bool BruteForceCast(const Scene& scene, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                    double min_range, double max_range, double* range, int* tri) {
  double best = max_range;
  int best_tri = -1;
  for (int i = 0; i < scene.size(); ++i) {
    const SceneTriangle& t = scene.triangle(i);
    const Eigen::Matrix3d m = (Eigen::Matrix3d() << -d, t.b - t.a, t.c - t.a).finished();
    if (std::abs(m.determinant()) < 1e-14) continue;
    const Eigen::Vector3d x = m.inverse() * (o - t.a);  // (range, u, v)
    if (x[1] < 0 || x[2] < 0 || x[1] + x[2] > 1) continue;
    if (x[0] > min_range && x[0] < best) {
      best = x[0];
      best_tri = i;
    }
  }
  *range = best;
  *tri = best_tri;
  return best_tri >= 0;
}

TEST(SceneTest, Planes3IsThreeMutuallyPerpendicularPlanes) {
  const Scene scene = MakePlanes3Scene(Planes3SceneOptions{});
  ASSERT_EQ(scene.size(), 6);
  const Eigen::Vector3d n_ground = scene.Normal(0), n_wall_a = scene.Normal(2),
                        n_wall_b = scene.Normal(4);
  EXPECT_NEAR(std::abs(n_ground.dot(n_wall_a)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(n_ground.dot(n_wall_b)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(n_wall_a.dot(n_wall_b)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(n_ground.z()), 1.0, 1e-12);
}

TEST(SceneTest, UrbanSceneIsDeterministicPerSeedAndHasEveryKind) {
  UrbanSceneOptions options;
  options.seed = 5;
  const Scene a = MakeUrbanScene(options);
  const Scene b = MakeUrbanScene(options);
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.triangle(i).a, b.triangle(i).a);
    ASSERT_EQ(a.triangle(i).c, b.triangle(i).c);
  }
  options.seed = 6;
  const Scene c = MakeUrbanScene(options);
  bool differs = c.size() != a.size();
  for (int i = 0; !differs && i < a.size(); ++i) differs = a.triangle(i).a != c.triangle(i).a;
  EXPECT_TRUE(differs);
  int counts[5] = {};
  for (int i = 0; i < a.size(); ++i) ++counts[static_cast<int>(a.info(i).kind)];
  EXPECT_EQ(counts[0], 2);       // the ground quad
  EXPECT_GT(counts[1], 12 * 8);  // facades: 4 quads per building at least
  EXPECT_GT(counts[2], 12 * 3);  // roof faces
  EXPECT_GT(counts[3], 0);
  EXPECT_GT(counts[4], 20 * options.facets_per_tree / 2);
  // Sloped roofs: normals neither vertical nor horizontal.
  int sloped = 0;
  for (int i = 0; i < a.size(); ++i) {
    if (a.info(i).kind != SurfaceKind::kRoof) continue;
    const double nz = std::abs(a.Normal(i).z());
    if (nz > 0.6 && nz < 0.95) ++sloped;
  }
  EXPECT_GT(sloped, 12 * 3);
}

TEST(SceneTest, BadOptionsAreRejected) {
  UrbanSceneOptions options;
  options.building_count = -1;
  EXPECT_THROW(MakeUrbanScene(options), Error);
  Planes3SceneOptions planes;
  planes.size_m = 0.0;
  EXPECT_THROW(MakePlanes3Scene(planes), Error);
  Scene scene;
  EXPECT_THROW(scene.AddTriangle(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                 2.0 * Eigen::Vector3d::UnitX(), SurfaceInfo{}),
               Error);
}

TEST(RayCasterTest, KnownAnswersOnPlanes3) {
  const Scene scene = MakePlanes3Scene(Planes3SceneOptions{});
  const RayCaster caster(scene);
  RayHit hit;
  ASSERT_TRUE(caster.Cast(Eigen::Vector3d(10, 10, 30), -Eigen::Vector3d::UnitZ(), 0.5, 100, &hit));
  EXPECT_NEAR(hit.range_m, 30.0, 1e-12);
  EXPECT_NEAR(hit.cos_incidence, 1.0, 1e-12);
  EXPECT_EQ(scene.info(hit.triangle).kind, SurfaceKind::kGround);
  // Towards the wall x = 0 from x = 7: range 7.
  ASSERT_TRUE(caster.Cast(Eigen::Vector3d(7, 10, 5), -Eigen::Vector3d::UnitX(), 0.5, 100, &hit));
  EXPECT_NEAR(hit.range_m, 7.0, 1e-12);
  // Beyond max range, into the sky, and closer than min range: no return.
  EXPECT_FALSE(
      caster.Cast(Eigen::Vector3d(10, 10, 30), -Eigen::Vector3d::UnitZ(), 0.5, 29.9, &hit));
  EXPECT_FALSE(caster.Cast(Eigen::Vector3d(10, 10, 30), Eigen::Vector3d::UnitZ(), 0.5, 100, &hit));
  EXPECT_FALSE(
      caster.Cast(Eigen::Vector3d(10, 10, 0.3), -Eigen::Vector3d::UnitZ(), 0.5, 100, &hit));
}

TEST(RayCasterTest, AgreesWithBruteForceOnTheUrbanScene) {
  UrbanSceneOptions options;
  options.seed = 3;
  options.tree_count = 6;
  options.facets_per_tree = 120;
  const Scene scene = MakeUrbanScene(options);
  const RayCaster caster(scene);
  SimRandom rng(42);
  int hits = 0;
  for (int k = 0; k < 600; ++k) {
    const Eigen::Vector3d origin(rng.Uniform(-80, 80), rng.Uniform(-80, 80), rng.Uniform(15, 60));
    Eigen::Vector3d dir(rng.Gaussian(), rng.Gaussian(), -std::abs(rng.Gaussian()));
    dir.normalize();
    double ref_range;
    int ref_tri;
    const bool ref = BruteForceCast(scene, origin, dir, 0.5, 100.0, &ref_range, &ref_tri);
    RayHit hit;
    const bool got = caster.Cast(origin, dir, 0.5, 100.0, &hit);
    ASSERT_EQ(got, ref) << "ray " << k;
    if (!got) continue;
    ++hits;
    EXPECT_NEAR(hit.range_m, ref_range, 1e-9) << "ray " << k;
  }
  EXPECT_GT(hits, 300);
}

}  // namespace
}  // namespace boresight

#include "core/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/geometry/pose.h"
#include "core/sim/random.h"
#include "core/util/error.h"

namespace boresight {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// Rotates a plan-view offset by angle (counter-clockwise) and adds the centre.
Vector3d Place(const Vector2d& centre, double cos_a, double sin_a, double x, double y, double z) {
  return Vector3d(centre.x() + cos_a * x - sin_a * y, centre.y() + sin_a * x + cos_a * y, z);
}

// Draws happen in statement order (argument evaluation order is unspecified in C++), so a seed
// gives the same scene with every compiler.
Vector3d RandomVector(SimRandom* rng, double lo, double hi) {
  Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = rng->Uniform(lo, hi);
  return v;
}
Vector3d RandomGaussianVector(SimRandom* rng) {
  Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = rng->Gaussian();
  return v;
}
Vector2d RandomPoint2(SimRandom* rng, double half_extent_m) {
  Vector2d v;
  for (int k = 0; k < 2; ++k) v[k] = rng->Uniform(-half_extent_m, half_extent_m);
  return v;
}

struct Footprint {
  Vector2d centre;
  double radius_m;
};

bool Overlaps(const std::vector<Footprint>& used, const Vector2d& centre, double radius_m) {
  for (const auto& f : used) {
    if ((f.centre - centre).norm() < f.radius_m + radius_m) return true;
  }
  return false;
}

// A vertical n-sided prism with a flat top.
void AddPrism(Scene* scene, const Vector2d& centre, double radius_m, double z0, double z1,
              int sides, const SurfaceInfo& info) {
  for (int k = 0; k < sides; ++k) {
    const double a0 = 2.0 * kPi * k / sides, a1 = 2.0 * kPi * (k + 1) / sides;
    const Vector3d p0(centre.x() + radius_m * std::cos(a0), centre.y() + radius_m * std::sin(a0),
                      0);
    const Vector3d p1(centre.x() + radius_m * std::cos(a1), centre.y() + radius_m * std::sin(a1),
                      0);
    scene->AddQuad(Vector3d(p0.x(), p0.y(), z0), Vector3d(p1.x(), p1.y(), z0),
                   Vector3d(p1.x(), p1.y(), z1), Vector3d(p0.x(), p0.y(), z1), info);
    scene->AddTriangle(Vector3d(centre.x(), centre.y(), z1), Vector3d(p0.x(), p0.y(), z1),
                       Vector3d(p1.x(), p1.y(), z1), info);
  }
}

// A rectangular building of plan length x width (x along its own axis), eaves at
// eave_height_m, with a gable roof (ridge along x) or a hip roof.
void AddBuilding(Scene* scene, SimRandom* rng, const Vector2d& centre, double angle_rad,
                 double length_m, double width_m, double eave_height_m, double roof_pitch_rad,
                 bool hip, int object_id) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  const double hx = 0.5 * length_m, hy = 0.5 * width_m;
  const double ridge_z = eave_height_m + hy * std::tan(roof_pitch_rad);
  const SurfaceInfo wall{SurfaceKind::kWall, static_cast<float>(rng->Uniform(0.35, 0.7)),
                         object_id};
  const SurfaceInfo roof{SurfaceKind::kRoof, static_cast<float>(rng->Uniform(0.15, 0.4)),
                         object_id};
  auto P = [&](double x, double y, double z) { return Place(centre, c, s, x, y, z); };
  // Long facades (y = -hy and y = +hy).
  scene->AddQuad(P(-hx, -hy, 0), P(hx, -hy, 0), P(hx, -hy, eave_height_m),
                 P(-hx, -hy, eave_height_m), wall);
  scene->AddQuad(P(hx, hy, 0), P(-hx, hy, 0), P(-hx, hy, eave_height_m), P(hx, hy, eave_height_m),
                 wall);
  // End facades (x = +-hx).
  scene->AddQuad(P(hx, -hy, 0), P(hx, hy, 0), P(hx, hy, eave_height_m), P(hx, -hy, eave_height_m),
                 wall);
  scene->AddQuad(P(-hx, hy, 0), P(-hx, -hy, 0), P(-hx, -hy, eave_height_m),
                 P(-hx, hy, eave_height_m), wall);
  if (!hip) {
    // Gable: two roof planes meeting at a ridge along x; triangular gable walls at the ends.
    scene->AddQuad(P(-hx, -hy, eave_height_m), P(hx, -hy, eave_height_m), P(hx, 0, ridge_z),
                   P(-hx, 0, ridge_z), roof);
    scene->AddQuad(P(hx, hy, eave_height_m), P(-hx, hy, eave_height_m), P(-hx, 0, ridge_z),
                   P(hx, 0, ridge_z), roof);
    scene->AddTriangle(P(hx, -hy, eave_height_m), P(hx, hy, eave_height_m), P(hx, 0, ridge_z),
                       wall);
    scene->AddTriangle(P(-hx, hy, eave_height_m), P(-hx, -hy, eave_height_m), P(-hx, 0, ridge_z),
                       wall);
  } else {
    // Hip: four roof planes of the same pitch; the ridge is shorter by the width.
    const double rx = hx - hy;  // half ridge length (length > width is guaranteed)
    scene->AddQuad(P(-hx, -hy, eave_height_m), P(hx, -hy, eave_height_m), P(rx, 0, ridge_z),
                   P(-rx, 0, ridge_z), roof);
    scene->AddQuad(P(hx, hy, eave_height_m), P(-hx, hy, eave_height_m), P(-rx, 0, ridge_z),
                   P(rx, 0, ridge_z), roof);
    scene->AddTriangle(P(hx, -hy, eave_height_m), P(hx, hy, eave_height_m), P(rx, 0, ridge_z),
                       roof);
    scene->AddTriangle(P(-hx, hy, eave_height_m), P(-hx, -hy, eave_height_m), P(-rx, 0, ridge_z),
                       roof);
  }
}

// A tree: a trunk prism and a crown made of small randomly oriented facets inside an
// ellipsoid, so that it scatters returns the way foliage does.
void AddTree(Scene* scene, SimRandom* rng, const Vector2d& centre, int facets, int object_id) {
  const double trunk_height_m = rng->Uniform(1.5, 3.0);
  const double crown_radius_m = rng->Uniform(2.0, 4.0);
  const double crown_half_height_m = crown_radius_m * rng->Uniform(0.8, 1.3);
  const double trunk_radius_m = rng->Uniform(0.12, 0.25);
  AddPrism(scene, centre, trunk_radius_m, 0.0, trunk_height_m + crown_half_height_m, 6,
           SurfaceInfo{SurfaceKind::kVegetation, 0.3f, object_id});
  const Vector3d crown_centre(centre.x(), centre.y(), trunk_height_m + crown_half_height_m);
  for (int k = 0; k < facets; ++k) {
    Vector3d u;
    do {
      u = RandomVector(rng, -1.0, 1.0);
    } while (u.squaredNorm() > 1.0);
    const Vector3d p = crown_centre + Vector3d(crown_radius_m * u.x(), crown_radius_m * u.y(),
                                               crown_half_height_m * u.z());
    // Two random edge vectors of 0.15..0.5 m.
    Vector3d e1 = RandomGaussianVector(rng);
    Vector3d e2 = RandomGaussianVector(rng);
    e1 = e1.normalized() * rng->Uniform(0.15, 0.5);
    e2 = e2 - e2.dot(e1.normalized()) * e1.normalized();
    if (e2.norm() < 1e-6) continue;
    e2 = e2.normalized() * rng->Uniform(0.15, 0.5);
    scene->AddTriangle(p, p + e1, p + e2,
                       SurfaceInfo{SurfaceKind::kVegetation,
                                   static_cast<float>(rng->Uniform(0.2, 0.6)), object_id});
  }
}

}  // namespace

const char* SurfaceKindName(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::kGround:
      return "ground";
    case SurfaceKind::kWall:
      return "wall";
    case SurfaceKind::kRoof:
      return "roof";
    case SurfaceKind::kPole:
      return "pole";
    case SurfaceKind::kVegetation:
      return "vegetation";
  }
  return "unknown";
}

int Scene::AddTriangle(const Vector3d& a, const Vector3d& b, const Vector3d& c,
                       const SurfaceInfo& info) {
  if ((b - a).cross(c - a).norm() < 1e-12) throw Error("scene: degenerate triangle");
  triangles_.push_back(SceneTriangle{a, b, c});
  infos_.push_back(info);
  return static_cast<int>(triangles_.size()) - 1;
}

void Scene::AddQuad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d,
                    const SurfaceInfo& info) {
  AddTriangle(a, b, c, info);
  AddTriangle(a, c, d, info);
}

Vector3d Scene::Normal(int i) const {
  const SceneTriangle& t = triangles_[i];
  return (t.b - t.a).cross(t.c - t.a).normalized();
}

double Scene::DistanceToPlane(int i, const Vector3d& p) const {
  return std::abs(Normal(i).dot(p - triangles_[i].a));
}

std::string Scene::BriefReport() const {
  int counts[5] = {0, 0, 0, 0, 0};
  for (const auto& info : infos_) ++counts[static_cast<int>(info.kind)];
  std::ostringstream out;
  out << size() << " triangles (";
  for (int k = 0; k < 5; ++k) {
    out << (k ? ", " : "") << SurfaceKindName(static_cast<SurfaceKind>(k)) << " " << counts[k];
  }
  out << ")";
  return out.str();
}

void Planes3SceneOptions::Check() const {
  Require(size_m > 0.0, "planes3 scene: size_m must be > 0");
  Require(wall_height_m > 0.0, "planes3 scene: wall_height_m must be > 0");
}

Scene MakePlanes3Scene(const Planes3SceneOptions& options) {
  options.Check();
  const double s = options.size_m, h = options.wall_height_m;
  Scene scene;
  scene.AddQuad(Vector3d(0, 0, 0), Vector3d(s, 0, 0), Vector3d(s, s, 0), Vector3d(0, s, 0),
                SurfaceInfo{SurfaceKind::kGround, 0.4f, 0});
  scene.AddQuad(Vector3d(0, 0, 0), Vector3d(0, s, 0), Vector3d(0, s, h), Vector3d(0, 0, h),
                SurfaceInfo{SurfaceKind::kWall, 0.6f, 1});
  scene.AddQuad(Vector3d(s, 0, 0), Vector3d(0, 0, 0), Vector3d(0, 0, h), Vector3d(s, 0, h),
                SurfaceInfo{SurfaceKind::kWall, 0.6f, 2});
  return scene;
}

void UrbanSceneOptions::Check() const {
  Require(size_m >= 50.0, "urban scene: size_m must be >= 50");
  Require(building_count >= 0 && building_count <= 400, "urban scene: building_count in 0..400");
  Require(pole_count >= 0 && pole_count <= 1000, "urban scene: pole_count in 0..1000");
  Require(tree_count >= 0 && tree_count <= 1000, "urban scene: tree_count in 0..1000");
  Require(facets_per_tree >= 1 && facets_per_tree <= 5000,
          "urban scene: facets_per_tree in 1..5000");
}

Scene MakeUrbanScene(const UrbanSceneOptions& options) {
  options.Check();
  SimRandom rng(options.seed, /*stream=*/101);
  Scene scene;
  const double half = 0.5 * options.size_m;
  // The ground reaches well beyond the block so that every ray shorter than the VLP-16's
  // 100 m range from above the block finds it.
  const double g = half + 150.0;
  scene.AddQuad(Vector3d(-g, -g, 0), Vector3d(g, -g, 0), Vector3d(g, g, 0), Vector3d(-g, g, 0),
                SurfaceInfo{SurfaceKind::kGround, 0.25f, 0});
  int object_id = 1;
  std::vector<Footprint> used;
  // Buildings: a few discrete orientations plus a random tilt, so that facade and roof normals
  // point in many directions.
  const double orientations_deg[] = {0.0, 30.0, 45.0, 90.0, 120.0, 150.0};
  for (int k = 0, attempts = 0; k < options.building_count && attempts < 5000; ++attempts) {
    const double length_m = rng.Uniform(12.0, 24.0);
    const double width_m = rng.Uniform(8.0, std::min(14.0, length_m - 2.0));
    const double radius_m = 0.5 * std::hypot(length_m, width_m) + 3.0;
    const Vector2d centre = RandomPoint2(&rng, half - radius_m);
    const double angle_rad = DegToRad(orientations_deg[rng.UniformInt(6)] + rng.Uniform(-8.0, 8.0));
    const double eave_m = rng.Uniform(4.0, 11.0);
    const double pitch_rad = DegToRad(rng.Uniform(22.0, 42.0));
    const bool hip = rng.Uniform() < 0.45;
    if (Overlaps(used, centre, radius_m)) continue;
    used.push_back(Footprint{centre, radius_m});
    AddBuilding(&scene, &rng, centre, angle_rad, length_m, width_m, eave_m, pitch_rad, hip,
                object_id++);
    ++k;
  }
  for (int k = 0, attempts = 0; k < options.tree_count && attempts < 5000; ++attempts) {
    const Vector2d centre = RandomPoint2(&rng, half - 5.0);
    if (Overlaps(used, centre, 4.5)) continue;
    used.push_back(Footprint{centre, 4.5});
    AddTree(&scene, &rng, centre, options.facets_per_tree, object_id++);
    ++k;
  }
  for (int k = 0, attempts = 0; k < options.pole_count && attempts < 5000; ++attempts) {
    const Vector2d centre = RandomPoint2(&rng, half - 2.0);
    if (Overlaps(used, centre, 1.0)) continue;
    used.push_back(Footprint{centre, 1.0});
    const double pole_radius_m = rng.Uniform(0.1, 0.2);
    const double pole_height_m = rng.Uniform(6.0, 10.0);
    AddPrism(&scene, centre, pole_radius_m, 0.0, pole_height_m, 8,
             SurfaceInfo{SurfaceKind::kPole, 0.5f, object_id++});
    ++k;
  }
  return scene;
}

}  // namespace boresight

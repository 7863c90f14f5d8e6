#pragma once
// Synthetic scenes for simulated flights: triangle soups in the flight's local ENU frame
// (core/geometry/geodesy.h), z up, ground at z = 0. Every surface, including "round" or
// cluttered ones, is made of triangles so that one ray caster serves them all.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace boresight {

enum class SurfaceKind : std::uint8_t {
  kGround = 0,
  kWall = 1,        // vertical facade or target plane
  kRoof = 2,        // sloped roof face
  kPole = 3,        // thin vertical prism (lamp post, mast)
  kVegetation = 4,  // small random facets in tree-sized blobs (not planar)
};
const char* SurfaceKindName(SurfaceKind kind);

struct SceneTriangle {
  Eigen::Vector3d a, b, c;  // local ENU, m
};

struct SurfaceInfo {
  SurfaceKind kind = SurfaceKind::kGround;
  float reflectivity = 0.5f;   // 0..1, drives the simulated intensity
  std::int32_t object_id = 0;  // one id per object (building, tree, target plane)
};

class Scene {
 public:
  // Appends a triangle; returns its index. Degenerate triangles are rejected (Error).
  int AddTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  const SurfaceInfo& info);
  // Planar convex quad a-b-c-d as two triangles.
  void AddQuad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
               const Eigen::Vector3d& d, const SurfaceInfo& info);

  int size() const { return static_cast<int>(triangles_.size()); }
  const SceneTriangle& triangle(int i) const { return triangles_[i]; }
  const SurfaceInfo& info(int i) const { return infos_[i]; }
  // Unit normal (right-handed a->b->c).
  Eigen::Vector3d Normal(int i) const;
  // Unsigned distance of a point to the plane of triangle i, m.
  double DistanceToPlane(int i, const Eigen::Vector3d& point_in_local_m) const;
  // Number of triangles per kind, for summaries.
  std::string BriefReport() const;

 private:
  std::vector<SceneTriangle> triangles_;
  std::vector<SurfaceInfo> infos_;
};

// The thesis scene (Ferreira 2018, sec. 6.1, fig. 6.1): three mutually perpendicular planes
// meeting at a corner at the local origin: the ground z = 0 over [0, size] x [0, size], a wall
// in the plane x = 0 (y in [0, size]) and a wall in the plane y = 0 (x in [0, size]), both
// `wall_height_m` tall.
struct Planes3SceneOptions {
  double size_m = 60.0;         // side of the ground square and length of each wall, m
  double wall_height_m = 20.0;  // m
  void Check() const;
};
Scene MakePlanes3Scene(const Planes3SceneOptions& options);

// A small town block: ground, buildings with gable and hip roofs in several orientations
// (facades included), a few poles and trees whose crowns are clouds of small random facets.
struct UrbanSceneOptions {
  double size_m = 200.0;      // side of the square block centred on the origin, m
  int building_count = 12;    // buildings with gable or hip roofs
  int pole_count = 8;         // lamp posts / masts
  int tree_count = 20;        // vegetation blobs
  int facets_per_tree = 250;  // small random triangles per crown
  std::uint64_t seed = 1;     // all placement and shapes derive from it
  void Check() const;
};
Scene MakeUrbanScene(const UrbanSceneOptions& options);

}  // namespace boresight

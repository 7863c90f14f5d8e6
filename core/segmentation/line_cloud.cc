#include "core/segmentation/line_cloud.h"

#include <cmath>
#include <cstdint>
#include <unordered_set>

#include "core/util/error.h"

namespace boresight {
namespace {

struct VoxelKeyHash {
  std::size_t operator()(std::uint64_t k) const {
    return static_cast<std::size_t>(k * 0x9E3779B97F4A7C15ull >> 7);
  }
};

// 21 bits per axis (+-1048576 voxels): at 0.05 m that is +-52 km around the origin.
std::uint64_t VoxelKey(const Eigen::Vector3d& x, double inv_size) {
  auto axis = [&](double v) {
    const std::int64_t k = static_cast<std::int64_t>(std::floor(v * inv_size)) + (1 << 20);
    return static_cast<std::uint64_t>(
        std::min<std::int64_t>(std::max<std::int64_t>(k, 0), (1 << 21) - 1));
  };
  return axis(x.x()) | (axis(x.y()) << 21) | (axis(x.z()) << 42);
}

}  // namespace

void LineCloudOptions::Check() const {
  Require(voxel_size_m >= 0 && std::isfinite(voxel_size_m), "line_cloud.voxel_size_m must be >= 0");
  Require(min_range_m >= 0, "line_cloud.min_range_m must be >= 0");
  Require(max_range_m > min_range_m, "line_cloud.max_range_m must be > min_range_m");
}

LineCloud BuildLineCloud(const FlightLine& line, const LidarPoint* begin, const LidarPoint* end,
                         const PoseAtTime& local_from_body_at,
                         const Rigid3d& initial_body_from_lidar, const LineCloudOptions& options,
                         ProgressSink* progress) {
  options.Check();
  LineCloud cloud;
  cloud.line = line;
  cloud.raw_point_count = static_cast<std::size_t>(end - begin);
  const bool thin = options.voxel_size_m > 0;
  const double inv_size = thin ? 1.0 / options.voxel_size_m : 0.0;
  std::unordered_set<std::uint64_t, VoxelKeyHash> occupied;
  const double min_r2 = options.min_range_m * options.min_range_m;
  const double max_r2 = options.max_range_m * options.max_range_m;
  std::size_t done = 0;
  const std::size_t total = cloud.raw_point_count;
  for (const LidarPoint* p = begin; p != end; ++p, ++done) {
    if ((done & 0x3FFFF) == 0 && progress != nullptr) {
      if (progress->IsCancelRequested()) throw Cancelled{};
      progress->Update("line " + std::to_string(line.id) + ": posing points",
                       total ? static_cast<double>(done) / total : 1.0);
    }
    const double r2 = p->point_in_lidar_m.cast<double>().squaredNorm();
    if (r2 < min_r2 || r2 > max_r2 || !std::isfinite(r2)) continue;
    if (!line.Contains(p->time_gps_sow)) continue;
    const Rigid3d pose = local_from_body_at(p->time_gps_sow);
    if (thin) {
      const Eigen::Vector3d x =
          pose * (initial_body_from_lidar * p->point_in_lidar_m.cast<double>());
      if (!occupied.insert(VoxelKey(x, inv_size)).second) continue;
    }
    PosedPoint q;
    q.local_from_body_rotation = Eigen::Quaterniond(pose.rotation);
    q.local_from_body_translation_m = pose.translation;
    q.point_in_lidar_m = p->point_in_lidar_m;
    q.time_since_line_start_s = static_cast<float>(p->time_gps_sow - line.begin_time_gps_sow);
    q.intensity = p->intensity;
    q.laser_id = p->laser_id;
    cloud.points.push_back(q);
  }
  if (options.max_points > 0 && cloud.points.size() > options.max_points) {
    // Even thinning in time order keeps the coverage.
    std::vector<PosedPoint> kept;
    kept.reserve(options.max_points);
    const double step = static_cast<double>(cloud.points.size()) / options.max_points;
    for (std::size_t k = 0; k < options.max_points; ++k) {
      kept.push_back(cloud.points[static_cast<std::size_t>(k * step)]);
    }
    cloud.points.swap(kept);
  }
  cloud.points.shrink_to_fit();
  cloud.line.point_count = cloud.raw_point_count;
  return cloud;
}

void GeoreferenceLine(const LineCloud& cloud, const Rigid3d& body_from_lidar,
                      std::vector<Eigen::Vector3d>* points_in_local_m) {
  points_in_local_m->resize(cloud.points.size());
  const Eigen::Matrix3d r = body_from_lidar.rotation;
  const Eigen::Vector3d t = body_from_lidar.translation;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const PosedPoint& p = cloud.points[i];
    (*points_in_local_m)[i] =
        p.local_from_body_rotation * (r * p.point_in_lidar_m.cast<double>() + t) +
        p.local_from_body_translation_m;
  }
}

void GeoreferenceLineForDisplay(const LineCloud& cloud, const Rigid3d& body_from_lidar,
                                const Eigen::Vector3d& origin_in_local_m, std::size_t stride,
                                std::vector<Eigen::Vector3f>* points_m) {
  if (stride == 0) stride = 1;
  points_m->clear();
  points_m->reserve(cloud.points.size() / stride + 1);
  const Eigen::Matrix3d r = body_from_lidar.rotation;
  const Eigen::Vector3d t = body_from_lidar.translation;
  for (std::size_t i = 0; i < cloud.points.size(); i += stride) {
    const PosedPoint& p = cloud.points[i];
    const Eigen::Vector3d x =
        p.local_from_body_rotation * (r * p.point_in_lidar_m.cast<double>() + t) +
        p.local_from_body_translation_m - origin_in_local_m;
    points_m->push_back(x.cast<float>());
  }
}

}  // namespace boresight

// LineCloudBuilder: routing points by time into their lines' voxel grids in one pass, in any
// order, with memory that grows with the kept voxels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <tuple>
#include <vector>

#include "core/segmentation/line_cloud.h"
#include "core/segmentation/voxel_index.h"
#include "core/util/error.h"

namespace boresight {
namespace {

FlightLine Line(int id, double begin, double end) {
  FlightLine line;
  line.id = id;
  line.begin_time_gps_sow = begin;
  line.end_time_gps_sow = end;
  return line;
}

// A platform 30 m above the ground going back and forth over the same 20 m x 20 m patch.
Rigid3d Hover(double t) {
  Rigid3d pose;
  pose.rotation = RotationZ(0.2 * std::sin(0.5 * t));
  pose.translation = Eigen::Vector3d(5.0 * std::sin(0.3 * t), 2.0 * std::cos(0.2 * t), 30.0);
  return pose;
}

// `rate` ground hits per second over [t0, t1), as the sensor sees them (identity extrinsics).
// Every 7th point repeats the previous one's time (a second return), so ties are exercised.
LidarPoints GroundHits(double t0, double t1, double rate, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  LidarPoints points;
  const std::size_t n = static_cast<std::size_t>((t1 - t0) * rate);
  for (std::size_t i = 0; i < n; ++i) {
    LidarPoint p;
    p.time_gps_sow = (i % 7 == 6 && i > 0) ? points.back().time_gps_sow : t0 + i / rate;
    const Eigen::Vector3d ground(u(rng), u(rng), 0.0);
    p.point_in_lidar_m = (Hover(p.time_gps_sow).Inverse() * ground).cast<float>();
    p.intensity = static_cast<std::uint8_t>(i % 251);
    p.laser_id = static_cast<std::uint8_t>(i % 16);
    points.push_back(p);
  }
  return points;
}

void ExpectSameCloud(const LineCloud& a, const LineCloud& b) {
  EXPECT_EQ(a.line.id, b.line.id);
  EXPECT_EQ(a.raw_point_count, b.raw_point_count);
  EXPECT_EQ(a.line.point_count, b.line.point_count);
  ASSERT_EQ(a.points.size(), b.points.size()) << "line " << a.line.id;
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const PosedPoint& p = a.points[i];
    const PosedPoint& q = b.points[i];
    ASSERT_EQ(p.point_in_lidar_m, q.point_in_lidar_m) << "line " << a.line.id << " point " << i;
    ASSERT_EQ(p.local_from_body_rotation, q.local_from_body_rotation);
    ASSERT_EQ(p.local_from_body_translation_m, q.local_from_body_translation_m);
    ASSERT_EQ(p.time_since_line_start_s, q.time_since_line_start_s);
    ASSERT_EQ(p.intensity, q.intensity);
    ASSERT_EQ(p.laser_id, q.laser_id);
  }
}

TEST(LineCloudBuilder, ShuffledPointsGiveTheCloudsOfTheStablySortedPoints) {
  const std::vector<FlightLine> lines = {Line(0, 101.0, 104.0), Line(3, 105.0, 107.5),
                                         Line(4, 108.0, 109.0)};
  LidarPoints stream = GroundHits(100.0, 110.0, 20000.0, 5);
  // Out of order the way readers can be: blocks swapped, plus a few points far out of place.
  std::mt19937 rng(9);
  for (std::size_t b = 0; b + 2000 <= stream.size(); b += 4000) {
    std::swap_ranges(stream.begin() + b, stream.begin() + b + 1000, stream.begin() + b + 1000);
  }
  std::uniform_int_distribution<std::size_t> any(0, stream.size() - 1);
  for (int k = 0; k < 3000; ++k) std::swap(stream[any(rng)], stream[any(rng)]);

  LineCloudOptions options;
  options.voxel_size_m = 0.5;  // many points per voxel: replacements happen
  options.max_points = 1000;   // and thinning (1600 voxels of the patch)
  LineCloudBuilder builder(lines, Hover, Rigid3d(), options);
  for (std::size_t b = 0; b < stream.size(); b += 777) {
    builder.Add(stream.data() + b, stream.data() + std::min(stream.size(), b + 777));
  }
  EXPECT_EQ(builder.points_added(), stream.size());
  const std::vector<LineCloud> clouds = builder.Finish();
  ASSERT_EQ(clouds.size(), lines.size());

  LidarPoints sorted = stream;
  std::stable_sort(sorted.begin(), sorted.end(), [](const LidarPoint& a, const LidarPoint& b) {
    return a.time_gps_sow < b.time_gps_sow;
  });
  auto time_at = [&](std::size_t i) { return sorted[i].time_gps_sow; };
  std::size_t inside = 0;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const IndexRange range = PointRangeOfLine(sorted.size(), time_at, lines[l]);
    const LineCloud expected = BuildLineCloud(lines[l], sorted.data() + range.begin,
                                              sorted.data() + range.end, Hover, Rigid3d(), options);
    ExpectSameCloud(clouds[l], expected);
    EXPECT_EQ(clouds[l].points.size(), 1000u);
    inside += range.size();
  }
  EXPECT_EQ(builder.points_outside_lines(), stream.size() - inside);
  EXPECT_EQ(builder.kept_points(), 0u);  // Finish empties the builder
}

// Batches posed on several threads give the clouds, counts and late points of one thread,
// bit for bit, whatever the thread count and batch size; points out of order, outside the
// lines and out of range included.
TEST(LineCloudBuilder, PosingOnThreadsGivesTheSameBits) {
  const std::vector<FlightLine> lines = {Line(0, 101.0, 104.0), Line(3, 105.0, 107.5),
                                         Line(4, 108.0, 109.0)};
  LidarPoints stream = GroundHits(100.0, 110.0, 20000.0, 8);
  std::mt19937 rng(13);
  std::uniform_int_distribution<std::size_t> any(0, stream.size() - 1);
  for (int k = 0; k < 3000; ++k) std::swap(stream[any(rng)], stream[any(rng)]);
  for (std::size_t i = 0; i < stream.size(); i += 97) stream[i].point_in_lidar_m *= 10.0f;
  LineCloudOptions options;
  options.voxel_size_m = 0.5;
  options.max_range_m = 60.0;  // the points made 10x farther are dropped
  auto build = [&](int threads, std::size_t batch) {
    LineCloudOptions o = options;
    o.threads = threads;
    LineCloudBuilder builder(lines, Hover, Rigid3d(), o);
    int made = 0;
    builder.PoseOnThreads([&made] {
      ++made;
      return PoseAtTime(Hover);
    });
    EXPECT_EQ(made, std::max(threads, 1) - 1);
    const std::size_t half = stream.size() / 2;
    for (std::size_t b = 0; b < half; b += batch)
      builder.Add(stream.data() + b, stream.data() + std::min(half, b + batch));
    builder.FinishLinesBefore(104.5);  // the later points of line 0 are late
    for (std::size_t b = half; b < stream.size(); b += batch)
      builder.Add(stream.data() + b, stream.data() + std::min(stream.size(), b + batch));
    const std::uint64_t late = builder.late_points();
    const std::uint64_t outside = builder.points_outside_lines();
    return std::make_tuple(builder.Finish(), late, outside);
  };
  const auto [reference, late, outside] = build(1, 1);
  EXPECT_GT(late, 0u);
  EXPECT_GT(outside, 0u);
  for (const int threads : {2, 3, 4}) {
    for (const std::size_t batch : {5000u, 33333u, 200000u}) {
      SCOPED_TRACE(testing::Message() << threads << " threads, batches of " << batch);
      const auto [clouds, late_n, outside_n] = build(threads, batch);
      EXPECT_EQ(late_n, late);
      EXPECT_EQ(outside_n, outside);
      ASSERT_EQ(clouds.size(), reference.size());
      for (std::size_t l = 0; l < clouds.size(); ++l) ExpectSameCloud(clouds[l], reference[l]);
    }
  }
  options.threads = kMaxPosingThreads + 1;
  EXPECT_THROW(LineCloudBuilder(lines, Hover, Rigid3d(), options), Error);
}

TEST(LineCloudBuilder, KeepsAllPointsWithoutAVoxelGridAndDropsOutOfRange) {
  LidarPoints points = GroundHits(0.0, 1.0, 1000.0, 2);
  points[10].point_in_lidar_m = Eigen::Vector3f(0.1f, 0.0f, 0.0f);  // on the airframe
  LineCloudOptions options;
  options.voxel_size_m = 0.0;
  LineCloudBuilder builder({Line(0, 0.0, 1.0)}, Hover, Rigid3d(), options);
  builder.Add(points.data(), points.data() + points.size());
  const std::vector<LineCloud> clouds = builder.Finish();
  ASSERT_EQ(clouds.size(), 1u);
  EXPECT_EQ(clouds[0].raw_point_count, points.size());
  EXPECT_EQ(clouds[0].points.size(), points.size() - 1);
}

TEST(LineCloudBuilder, KeepsTheEarliestPointOfEveryVoxelAsABruteForceGridDoes) {
  // Points over a 40 m x 40 m x 6 m box around the local origin (negative and positive voxel
  // indices, dense and sparse parts, many 4x4x4 bricks), in time order, every 5th a tie.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-20.0, 20.0), h(-3.0, 3.0), dense(-1.0, 1.0);
  const Rigid3d extrinsics{RotationZ(0.3), Eigen::Vector3d(0.1, -0.2, 0.05)};
  LidarPoints points;
  for (int i = 0; i < 60000; ++i) {
    LidarPoint p;
    p.time_gps_sow = i % 5 == 4 ? points.back().time_gps_sow : 1e-4 * i;
    const Eigen::Vector3d local = i % 3 == 0
                                      ? Eigen::Vector3d(dense(rng), dense(rng), 0.5 * dense(rng))
                                      : Eigen::Vector3d(u(rng), u(rng), h(rng));
    const Rigid3d body_from_lidar_inverse = extrinsics.Inverse();
    p.point_in_lidar_m =
        (body_from_lidar_inverse * (Hover(p.time_gps_sow).Inverse() * local)).cast<float>();
    p.laser_id = static_cast<std::uint8_t>(i % 16);
    points.push_back(p);
  }
  LineCloudOptions options;
  options.voxel_size_m = 0.25;
  options.max_points = 0;
  options.min_range_m = 0.0;
  options.max_range_m = 1000.0;
  LineCloudBuilder builder({Line(0, 0.0, 10.0)}, Hover, extrinsics, options);
  for (std::size_t b = 0; b < points.size(); b += 7000) {
    builder.Add(points.data() + b, points.data() + std::min(points.size(), b + 7000));
  }
  const LineCloud cloud = std::move(builder.Finish().front());
  // The reference: the first point of each voxel, the voxel taken as the builder takes it.
  std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, std::size_t> first;
  std::vector<std::size_t> expected;
  const double inverse_size = 1.0 / options.voxel_size_m;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d x =
        Hover(points[i].time_gps_sow) * (extrinsics * points[i].point_in_lidar_m.cast<double>());
    const auto key = std::make_tuple(static_cast<std::int64_t>(std::floor(x.x() * inverse_size)),
                                     static_cast<std::int64_t>(std::floor(x.y() * inverse_size)),
                                     static_cast<std::int64_t>(std::floor(x.z() * inverse_size)));
    if (first.emplace(key, i).second) expected.push_back(i);
  }
  ASSERT_GT(expected.size(), 20000u);  // most of the sparse part, few of the dense part
  ASSERT_LT(expected.size(), 50000u);
  ASSERT_EQ(cloud.points.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const LidarPoint& p = points[expected[k]];
    ASSERT_EQ(cloud.points[k].point_in_lidar_m, p.point_in_lidar_m) << "kept point " << k;
    ASSERT_EQ(cloud.points[k].time_since_line_start_s, static_cast<float>(p.time_gps_sow));
  }
}

TEST(VoxelIndex, StoresOneValuePerKeyAcrossManyBricksAndAfterAReset) {
  // Keys over 40 000 bricks (a brick's 64 values come 8192 bricks to a 2 MiB chunk, so five
  // chunks) in random order, each key twice: the first insert stores, the second finds it.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-200.0, 200.0), h(-10.0, 10.0);
  std::vector<std::uint64_t> keys;
  std::map<std::uint64_t, std::uint32_t> reference;
  for (int i = 0; i < 120000; ++i) {
    const std::uint64_t key = VoxelKey(Eigen::Vector3d(u(rng), u(rng), h(rng)), 1.0);
    keys.push_back(key);
    reference.emplace(key, static_cast<std::uint32_t>(reference.size()));
  }
  VoxelIndex index;
  for (int pass = 0; pass < 2; ++pass) {  // the second after a Reset, on the same memory
    std::map<std::uint64_t, std::uint32_t> stored;
    for (const std::uint64_t key : keys) {
      const std::uint32_t next = static_cast<std::uint32_t>(stored.size());
      const auto [value, inserted] = index.Insert(key, next);
      ASSERT_EQ(inserted, stored.count(key) == 0) << "key " << key;
      if (inserted) stored.emplace(key, next);
      ASSERT_EQ(*value, stored.at(key));
      ASSERT_EQ(*value, reference.at(key));
    }
    ASSERT_EQ(stored.size(), reference.size());
    // 40 000 bricks' blocks at least (the index counts its bytes for the memory report).
    EXPECT_GT(index.Bytes(), std::size_t{40000} * 64 * sizeof(std::uint32_t));
    index.Reset();
  }
  // Moved, the index keeps its values; the one moved from is empty and serves again.
  for (const std::uint64_t key : keys) index.Insert(key, reference.at(key));
  VoxelIndex moved = std::move(index);
  EXPECT_EQ(index.Bytes(), 0u);  // NOLINT(bugprone-use-after-move): empty by design
  for (const auto& [key, value] : reference) {
    const auto [stored, inserted] = moved.Insert(key, 0);
    ASSERT_FALSE(inserted);
    ASSERT_EQ(*stored, value);
  }
  // The last keys first: their bricks are the ones the index last looked up.
  std::map<std::uint64_t, std::uint32_t> again;
  for (std::size_t k = keys.size() - 1; k + 1000 >= keys.size(); --k) {
    const std::uint32_t next = static_cast<std::uint32_t>(again.size());
    const auto [value, inserted] = index.Insert(keys[k], next);
    ASSERT_EQ(inserted, again.count(keys[k]) == 0);
    if (inserted) again.emplace(keys[k], next);
    ASSERT_EQ(*value, again.at(keys[k]));
  }
}

TEST(VoxelIndex, BricksStackedInZKeepTheirOwnValues) {
  // A 3 km tall column of 0.2 m voxels over a 2 x 2 m patch (bricks differing only in z, as on
  // a wall or a mast): every voxel its own value, found again.
  VoxelIndex index;
  std::vector<std::uint64_t> keys;
  for (int z = 0; z < 15000; ++z) {
    for (int x = 0; x < 10; ++x) {
      for (int y = 0; y < 10; y += 3)
        keys.push_back(
            VoxelKey(Eigen::Vector3d(x, y, z) * 0.2 + Eigen::Vector3d::Constant(0.1), 5.0));
    }
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    ASSERT_TRUE(index.Insert(keys[i], static_cast<std::uint32_t>(i)).second) << "voxel " << i;
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto [value, inserted] = index.Insert(keys[i], 0);
    ASSERT_FALSE(inserted);
    ASSERT_EQ(*value, static_cast<std::uint32_t>(i)) << "voxel " << i;
  }
}

TEST(LineCloudBuilder, MemoryGrowsWithKeptVoxelsNotWithRawPoints) {
  // The same patch flown for 20 s and for 40 s: twice the raw points, the same voxels.
  LineCloudOptions options;  // 0.2 m voxels
  auto build = [&](double duration_s, std::size_t* raw, std::size_t* peak_bytes) {
    const LidarPoints points = GroundHits(0.0, duration_s, 40000.0, 7);
    LineCloudBuilder builder({Line(0, 0.0, duration_s)}, Hover, Rigid3d(), options);
    *peak_bytes = 0;
    for (std::size_t b = 0; b < points.size(); b += 10000) {
      builder.Add(points.data() + b, points.data() + std::min(points.size(), b + 10000));
      *peak_bytes = std::max(*peak_bytes, builder.BytesUsed());
    }
    std::vector<LineCloud> clouds = builder.Finish();
    *raw = clouds[0].raw_point_count;
    return clouds[0];
  };
  std::size_t raw_short = 0, raw_long = 0, peak_short = 0, peak_long = 0;
  const LineCloud short_cloud = build(20.0, &raw_short, &peak_short);
  const LineCloud long_cloud = build(40.0, &raw_long, &peak_long);
  EXPECT_EQ(raw_long, 2 * raw_short);
  const double cloud_ratio = static_cast<double>(LineCloudBytes(long_cloud)) /
                             static_cast<double>(LineCloudBytes(short_cloud));
  const double peak_ratio = static_cast<double>(peak_long) / static_cast<double>(peak_short);
  EXPECT_LT(cloud_ratio, 1.1) << LineCloudBytes(short_cloud) << " -> "
                              << LineCloudBytes(long_cloud);
  EXPECT_LT(peak_ratio, 1.3) << peak_short << " -> " << peak_long;
  // A few dozen bytes per raw point at most, while building.
  EXPECT_LT(static_cast<double>(peak_long) / raw_long, 20.0);
  EXPECT_EQ(LineCloudBytes(long_cloud), long_cloud.points.size() * sizeof(PosedPoint));
}

TEST(LineCloudBuilder, LinesFinishedEarlyAreTheSameAndLatePointsAreCounted) {
  const std::vector<FlightLine> lines = {Line(0, 0.5, 2.0), Line(1, 3.0, 4.5)};
  const LidarPoints points = GroundHits(0.0, 5.0, 20000.0, 4);
  LineCloudOptions options;
  options.max_points = 3000;
  LineCloudBuilder all_at_end(lines, Hover, Rigid3d(), options);
  all_at_end.Add(points.data(), points.data() + points.size());
  const std::vector<LineCloud> expected = all_at_end.Finish();

  LineCloudBuilder early(lines, Hover, Rigid3d(), options);
  std::size_t bytes_before = 0, bytes_after = 0;
  for (std::size_t b = 0; b < points.size(); b += 1000) {
    early.Add(points.data() + b, points.data() + std::min(points.size(), b + 1000));
    if (points[b].time_gps_sow > 2.5 && bytes_before == 0) {
      bytes_before = early.BytesUsed();
      early.FinishLinesBefore(2.5);  // line 0 only
      bytes_after = early.BytesUsed();
    }
  }
  EXPECT_LT(bytes_after, bytes_before);  // the voxel index and the unthinned points are gone
  EXPECT_EQ(early.late_points(), 0u);
  LidarPoint late = points[20000];  // t = 1.0: line 0, already finished
  early.Add(late);
  EXPECT_EQ(early.late_points(), 1u);
  const std::vector<LineCloud> clouds = early.Finish();
  ASSERT_EQ(clouds.size(), 2u);
  for (std::size_t l = 0; l < 2; ++l) ExpectSameCloud(clouds[l], expected[l]);
}

TEST(LineCloudBuilder, RejectsOverlappingOrUnsortedLines) {
  EXPECT_THROW(LineCloudBuilder({Line(0, 0.0, 2.0), Line(1, 1.5, 3.0)}, Hover, Rigid3d(),
                                LineCloudOptions()),
               Error);
  EXPECT_THROW(LineCloudBuilder({Line(0, 2.0, 1.0)}, Hover, Rigid3d(), LineCloudOptions()), Error);
  LineCloudOptions bad;
  bad.voxel_size_m = -1.0;
  EXPECT_THROW(LineCloudBuilder({Line(0, 0.0, 1.0)}, Hover, Rigid3d(), bad), Error);
}

}  // namespace
}  // namespace boresight

namespace boresight {
namespace {

// A 20 s trajectory turning and climbing near (47 N, 8 E), 10 records per second.
std::shared_ptr<const Trajectory> TurningTrajectory() {
  std::vector<NavRecord> records;
  for (int k = 0; k <= 200; ++k) {
    NavRecord r;
    r.time_gps_sow = 1000.0 + 0.1 * k;
    r.position = {47.0 * M_PI / 180 + 1e-6 * k, 8.0 * M_PI / 180 + 2e-6 * k, 500.0 + 0.2 * k};
    r.roll_rad = 0.2 * std::sin(0.3 * k);
    r.pitch_rad = 0.05 * std::cos(0.2 * k);
    r.heading_rad = 0.01 * k;
    records.push_back(r);
  }
  return std::make_shared<const Trajectory>(std::move(records), "turning");
}

// Re-posing a cloud takes each point's pose at its time + the correction, clamped to the
// trajectory; RePosedPoint gives the same bits point by point, and re-posing back restores the
// poses the cloud was built with.
TEST(RePoseLineCloud, TakesThePosesAtTheCorrectedTimeAndRePosedPointAgrees) {
  const auto trajectory = TurningTrajectory();
  LineCloud cloud;
  cloud.line = Line(0, 1002.0, 1019.5);
  cloud.trajectory = trajectory;
  Trajectory::Cursor build_cursor(*trajectory);
  for (int i = 0; i < 500; ++i) {
    PosedPoint p;
    p.time_since_line_start_s = static_cast<float>(0.035 * i);
    const PoseWithQuaternion pose =
        build_cursor.LocalPoseAt(1002.0 + p.time_since_line_start_s);  // as the builder poses
    p.local_from_body_rotation.SetFromUnitQuaternion(pose.rotation_quaternion);
    p.local_from_body_translation_m = pose.pose.translation;
    p.point_in_lidar_m = Eigen::Vector3f(1.0f + 0.01f * i, -2.0f, 20.0f);
    cloud.points.push_back(p);
  }
  const LineCloud built = cloud;
  for (const double correction_s : {0.005, -0.02, 3.0}) {  // 3 s: the last points clamp
    Trajectory::Cursor cursor(*trajectory);
    std::vector<PosedPoint> one_by_one;
    for (const PosedPoint& p : built.points) {
      one_by_one.push_back(RePosedPoint(built, p, correction_s, &cursor));
    }
    LineCloud moved = built;
    RePoseLineCloud(&moved, correction_s);
    EXPECT_EQ(moved.time_offset_correction_s, correction_s);
    Trajectory::Cursor check(*trajectory);
    for (std::size_t i = 0; i < moved.points.size(); ++i) {
      const PosedPoint& p = moved.points[i];
      ASSERT_TRUE(p.local_from_body_rotation == one_by_one[i].local_from_body_rotation &&
                  p.local_from_body_translation_m == one_by_one[i].local_from_body_translation_m)
          << correction_s << " " << i;
      const double t =
          std::min(1002.0 + correction_s + p.time_since_line_start_s, trajectory->end_time());
      const Rigid3d truth = check.LocalFromBodyAt(t);
      EXPECT_LT((p.local_from_body_translation_m.vector() - truth.translation).norm(), 1e-3);
    }
    RePoseLineCloud(&moved, 0.0);
    for (std::size_t i = 0; i < moved.points.size(); ++i) {
      ASSERT_TRUE(moved.points[i].local_from_body_rotation ==
                      built.points[i].local_from_body_rotation &&
                  moved.points[i].local_from_body_translation_m ==
                      built.points[i].local_from_body_translation_m)
          << i;
    }
  }
}

}  // namespace
}  // namespace boresight

// The strip-difference map on hand-made clouds whose cell differences are known exactly.

#include "core/qa/strip_difference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "core/util/error.h"
#include "tests/core/qa/qa_test_clouds.h"

namespace boresight {
namespace {

using testing::MakeCloud;

// Points on a 0.1 m plan grid (cell-centred, never on a cell border) over
// [x0, x1) x [y0, y1), heights from `up`.
void AddGrid(double x0, double x1, double y0, double y1,
             const std::function<double(double, double)>& up, std::vector<Eigen::Vector3d>* out) {
  for (int i = 0; x0 + 0.1 * i + 0.05 < x1; ++i) {
    for (int j = 0; y0 + 0.1 * j + 0.05 < y1; ++j) {
      const double x = x0 + 0.1 * i + 0.05, y = y0 + 0.1 * j + 0.05;
      out->emplace_back(x, y, up(x, y));
    }
  }
}

// Line 0 is flat at 0 over [0, 4) x [0, 2); line 1 is the plane 0.10 + 0.05 x (2.9 deg) over
// [2, 6) x [0, 2): they overlap in cells ix 2..3, iy 0..1 with dz = 0.10 + 0.05 x_centre, i.e.
// 0.225 m (ix 2) and 0.275 m (ix 3). Cells that must be left out:
//   (1, 0), (1, 1): line 1 has a 4 cm sliver there (not spread); line 0 is fine.
//   (2, 2): line 0 is a +-0.2 m checkerboard (not planar); line 1 fine.
//   (3, 2): line 1 has 5 points (too few); line 0 fine.
//   (0, 3): both lines on a 45 deg slope (too steep).
TEST(StripDifferenceTest, HandComputedCellsAndExclusions) {
  const auto flat = [](double, double) { return 0.0; };
  const auto tilted = [](double x, double) { return 0.10 + 0.05 * x; };
  const auto steep = [](double x, double) { return x; };
  std::vector<Eigen::Vector3d> line0, line1;
  AddGrid(0, 4, 0, 2, flat, &line0);
  AddGrid(2, 6, 0, 2, tilted, &line1);
  for (int j = 0; j < 20; ++j) {  // the sliver: x in {1.965, 1.985}
    line1.emplace_back(1.965, 0.05 + 0.1 * j, tilted(1.965, 0));
    line1.emplace_back(1.985, 0.05 + 0.1 * j, tilted(1.985, 0));
  }
  AddGrid(
      2, 3, 2, 3,
      [](double x, double y) {
        return ((static_cast<int>(std::floor(x * 10)) + static_cast<int>(std::floor(y * 10))) % 2)
                   ? 0.2
                   : -0.2;
      },
      &line0);
  AddGrid(2, 3, 2, 3, tilted, &line1);
  AddGrid(3, 4, 2, 3, flat, &line0);
  for (int k = 0; k < 5; ++k) line1.emplace_back(3.1 + 0.15 * k, 2.1 + 0.15 * k, 0.3);
  AddGrid(0, 1, 3, 4, steep, &line0);
  AddGrid(0, 1, 3, 4, steep, &line1);
  const std::vector<LineCloud> clouds = {MakeCloud(0, line0), MakeCloud(1, line1)};

  StripDifferenceOptions options;  // 1 m cells, 8 points, 3 cm RMS, 20 deg
  const StripDifferenceMap map = ComputeStripDifferenceMap(clouds, Rigid3d::Identity(), options);
  ASSERT_EQ(map.cells.size(), 4u);
  const int expected_ix[] = {2, 3, 2, 3};
  const int expected_iy[] = {0, 0, 1, 1};
  const double expected_dz[] = {0.225, 0.275, 0.225, 0.275};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(map.cells[k].ix, expected_ix[k]) << k;
    EXPECT_EQ(map.cells[k].iy, expected_iy[k]) << k;
    EXPECT_EQ(map.cells[k].line_a, 0);
    EXPECT_EQ(map.cells[k].line_b, 1);
    EXPECT_NEAR(map.cells[k].dz_m, expected_dz[k], 1e-5) << k;
  }
  EXPECT_EQ(map.map_cells, 4u);
  EXPECT_NEAR(map.mean_m, 0.25, 1e-5);
  EXPECT_NEAR(map.rms_m, std::sqrt((2 * 0.225 * 0.225 + 2 * 0.275 * 0.275) / 4), 1e-5);
  ASSERT_EQ(map.pairs.size(), 1u);
  EXPECT_EQ(map.pairs[0].cells, 4u);
  EXPECT_NEAR(map.pairs[0].rms_m, map.rms_m, 1e-12);
  EXPECT_EQ(map.fits.not_spread, 2u);
  EXPECT_EQ(map.fits.not_planar, 1u);
  EXPECT_EQ(map.fits.too_few_points, 1u);
  EXPECT_EQ(map.fits.too_steep, 2u);
  // Line 0: 8 cells of [0, 4) x [0, 2) and (3, 2); line 1: 8 of [2, 6) x [0, 2) and (2, 2).
  EXPECT_EQ(map.fits.accepted, 18u);

  // On a reference map's cells: its (cell, pair)s only, without the RMS and slope tests (an
  // RMS limit that no fit passes on its own changes nothing).
  StripDifferenceMap reference = map;
  reference.cells.erase(reference.cells.begin() + 1);  // (3, 0)
  StripDifferenceOptions strict = options;
  strict.max_plane_rms_m = 1e-9;
  EXPECT_TRUE(ComputeStripDifferenceMap(clouds, Rigid3d::Identity(), strict).empty());
  const StripDifferenceMap on_reference =
      ComputeStripDifferenceMap(clouds, Rigid3d::Identity(), strict, nullptr, &reference);
  EXPECT_TRUE(on_reference.on_reference_cells);
  ASSERT_EQ(on_reference.cells.size(), 3u);
  EXPECT_EQ(on_reference.map_cells, 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(on_reference.cells[k].ix, reference.cells[k].ix);
    EXPECT_EQ(on_reference.cells[k].iy, reference.cells[k].iy);
    EXPECT_NEAR(on_reference.cells[k].dz_m, reference.cells[k].dz_m, 1e-9);
  }
  StripDifferenceOptions other_size = options;
  other_size.cell_size_m = 2.0;
  EXPECT_THROW(
      ComputeStripDifferenceMap(clouds, Rigid3d::Identity(), other_size, nullptr, &reference),
      Error);

  // With a 50 deg limit the steep cell counts, with dz 0 (the same surface).
  options.max_slope_deg = 50.0;
  const StripDifferenceMap steep_map =
      ComputeStripDifferenceMap(clouds, Rigid3d::Identity(), options);
  ASSERT_EQ(steep_map.cells.size(), 5u);
  EXPECT_EQ(steep_map.cells.back().iy, 3);
  EXPECT_NEAR(steep_map.cells.back().dz_m, 0.0, 1e-5);
}

// Line 1 is flown the other way (yaw 180 deg) over the same plane up = 0.1 east. A lever arm
// of 0.5 m forward moves line 0 0.5 m east and line 1 0.5 m west: its surface is then 0.1 m
// above line 0's everywhere (0.1 x 1 m). With identity extrinsics the lines agree.
TEST(StripDifferenceTest, UsesTheExtrinsicsGiven) {
  std::vector<Eigen::Vector3d> ground;
  AddGrid(
      0, 4, 0, 2, [](double x, double) { return 0.1 * x; }, &ground);
  const Eigen::Matrix3d yaw180 = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).matrix();
  const std::vector<LineCloud> clouds = {MakeCloud(0, ground), MakeCloud(1, ground, yaw180)};
  const StripDifferenceOptions options;

  const StripDifferenceMap aligned =
      ComputeStripDifferenceMap(clouds, Rigid3d::Identity(), options);
  ASSERT_EQ(aligned.cells.size(), 8u);
  EXPECT_LT(aligned.rms_m, 1e-5);

  Rigid3d lever;
  lever.translation = Eigen::Vector3d(0.5, 0.0, 0.0);
  const StripDifferenceMap after = ComputeStripDifferenceMap(clouds, lever, options);
  // Line 0 covers [0.5, 4.5), line 1 [-0.5, 3.5): both fill half a cell or more in ix 0..3.
  ASSERT_EQ(after.cells.size(), 8u);
  for (const CellDifference& c : after.cells) {
    EXPECT_GE(c.ix, 0);
    EXPECT_LE(c.ix, 3);
    EXPECT_NEAR(c.dz_m, 0.1, 1e-5) << c.ix << "," << c.iy;
  }
  EXPECT_NEAR(after.rms_m, 0.1, 1e-5);
  // Measured on the aligned map's cells: the same 8 cells, each 0.1 m apart.
  const StripDifferenceMap on_aligned =
      ComputeStripDifferenceMap(clouds, lever, options, nullptr, &aligned);
  ASSERT_EQ(on_aligned.cells.size(), 8u);
  EXPECT_NEAR(on_aligned.rms_m, 0.1, 1e-5);
}

TEST(StripDifferenceTest, HistogramCountsEveryCellAndBadInputIsRefused) {
  std::vector<CellDifference> cells(5);
  cells[0].dz_m = -0.5;   // below the range: first bin
  cells[1].dz_m = -0.01;  // bin 4 of 10 over +-0.1 (bins 2 cm wide)
  cells[2].dz_m = 0.0;    // bin 5
  cells[3].dz_m = 0.099;  // bin 9
  cells[4].dz_m = 3.0;    // above the range: last bin
  const DifferenceHistogram h = HistogramOf(cells, 0.1, 10);
  ASSERT_EQ(h.counts.size(), 10u);
  EXPECT_EQ(h.counts[0], 1u);
  EXPECT_EQ(h.counts[4], 1u);
  EXPECT_EQ(h.counts[5], 1u);
  EXPECT_EQ(h.counts[9], 2u);
  EXPECT_NEAR(h.bin_width_m, 0.02, 1e-12);
  EXPECT_TRUE(HistogramOf(cells, 0.0, 10).counts.empty());

  StripDifferenceOptions bad;
  bad.cell_size_m = 0.0;
  EXPECT_THROW(ComputeStripDifferenceMap({}, Rigid3d::Identity(), bad), Error);
  // No clouds, or a cloud with a non-finite point: an empty map, no crash.
  const StripDifferenceMap empty = ComputeStripDifferenceMap({}, Rigid3d::Identity(), {});
  EXPECT_TRUE(empty.empty());
  EXPECT_TRUE(std::isnan(empty.rms_m));
  const std::vector<LineCloud> odd = {
      testing::MakeCloud(0, {Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d(1e30, 1e30, 0)})};
  EXPECT_TRUE(ComputeStripDifferenceMap(odd, Rigid3d::Identity(), {}).empty());
}

}  // namespace
}  // namespace boresight

// Grid neighbours equal brute force, in 2D and 3D, including points exactly on cell borders.
#include <gtest/gtest.h>

#include <limits>

#include <algorithm>
#include <random>

#include "core/neighbor_grid.h"

namespace molten {
namespace {

template <int D>
std::vector<Vec<D>> randomPoints(std::size_t n, double extent, unsigned seed, double snap) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Vec<D>> x(n);
  for (auto& p : x)
    for (int k = 0; k < D; ++k) {
      p[k] = u(rng);
      if (snap > 0.0) p[k] = std::round(p[k] / snap) * snap;  // lands on cell borders and lattice
    }
  return x;
}

/// listed: only the points below it get lists (the others' lists are empty); all are candidates.
template <int D>
void expectBruteForce(const std::vector<Vec<D>>& x, double h, std::size_t listed = NeighborGrid<D>::kAllPoints) {
  NeighborGrid<D> grid;
  grid.build(x, h, listed);
  std::size_t total = 0;
  for (std::uint32_t i = 0; i < x.size(); ++i) {
    std::vector<std::uint32_t> expected;
    for (std::uint32_t j = 0; j < x.size() && i < listed; ++j)
      if (j != i && squaredNorm(x[j] - x[i]) < h * h) expected.push_back(j);
    auto got = grid.neighbors(i);
    std::vector<std::uint32_t> sorted(got.begin(), got.end());
    std::sort(sorted.begin(), sorted.end());
    ASSERT_EQ(sorted, expected) << "particle " << i;
    total += expected.size();
  }
  EXPECT_EQ(grid.totalNeighbors(), total);
  EXPECT_GT(total, x.size());  // the sets are dense enough to have neighbours
}

TEST(NeighborGrid, MatchesBruteForce3D) { expectBruteForce<3>(randomPoints<3>(3000, 1.0, 1, 0.0), 0.15); }
TEST(NeighborGrid, MatchesBruteForce2D) { expectBruteForce<2>(randomPoints<2>(3000, 1.0, 2, 0.0), 0.08); }
TEST(NeighborGrid, CellBorderPoints3D) { expectBruteForce<3>(randomPoints<3>(2500, 1.0, 3, 0.05), 0.1); }
TEST(NeighborGrid, CellBorderPoints2D) { expectBruteForce<2>(randomPoints<2>(2500, 1.0, 4, 0.025), 0.05); }
// As the SPH pair build uses it: lists for the fluid points (the first 1200) among boundary points.
TEST(NeighborGrid, ListsForTheFirstPointsOnly3D) { expectBruteForce<3>(randomPoints<3>(3000, 1.0, 5, 0.0), 0.15, 1200); }
TEST(NeighborGrid, ListsForTheFirstPointsOnly2D) { expectBruteForce<2>(randomPoints<2>(3000, 1.0, 6, 0.0), 0.08, 1200); }

// A binning-only build (the spatial sort's) keeps no per-point list arrays, and every list is empty;
// a later build with lists has them again.
TEST(NeighborGrid, BinningOnlyBuildHasEmptyLists) {
  const auto x = randomPoints<3>(2000, 1.0, 11, 0.0);
  NeighborGrid<3> grid;
  grid.build(x, 0.15);
  ASSERT_GT(grid.totalNeighbors(), x.size());
  grid.build(x, 0.15, 0);
  EXPECT_EQ(grid.totalNeighbors(), 0u);
  for (std::uint32_t i = 0; i < x.size(); ++i) ASSERT_TRUE(grid.neighbors(i).empty()) << "particle " << i;
  EXPECT_EQ(grid.sortedOrder().size(), x.size());
  expectBruteForce<3>(x, 0.15);
}

/// HigherFirst lists are the candidate-order lists stably partitioned into j > i, then j < i, and
/// neighborsAbove is their first part (Clavet's viscosity reads pairs in the order it always did).
template <int D>
void expectHigherFirstIsAStablePartition(const std::vector<Vec<D>>& x, double h) {
  NeighborGrid<D> plain, split;
  plain.build(x, h);
  split.build(x, h, NeighborGrid<D>::kAllPoints, NeighborGrid<D>::ListOrder::HigherFirst);
  EXPECT_EQ(plain.totalNeighbors(), split.totalNeighbors());
  for (std::uint32_t i = 0; i < x.size(); ++i) {
    std::vector<std::uint32_t> expected(plain.neighbors(i).begin(), plain.neighbors(i).end());
    std::stable_partition(expected.begin(), expected.end(), [i](std::uint32_t j) { return j > i; });
    const auto got = split.neighbors(i);
    ASSERT_EQ(std::vector<std::uint32_t>(got.begin(), got.end()), expected) << "particle " << i;
    const auto above = split.neighborsAbove(i);
    ASSERT_EQ(above.data(), got.data());
    ASSERT_EQ(above.size(), std::size_t(std::count_if(got.begin(), got.end(), [i](std::uint32_t j) { return j > i; })));
  }
}

TEST(NeighborGrid, HigherFirstIsAStablePartition3D) { expectHigherFirstIsAStablePartition<3>(randomPoints<3>(3000, 1.0, 7, 0.0), 0.15); }
TEST(NeighborGrid, HigherFirstIsAStablePartition2D) { expectHigherFirstIsAStablePartition<2>(randomPoints<2>(3000, 1.0, 8, 0.025), 0.08); }

TEST(NeighborGrid, SortedOrderIsAPermutationGroupedByCell) {
  auto x = randomPoints<3>(5000, 2.0, 5, 0.0);
  NeighborGrid<3> grid;
  grid.build(x, 0.2);
  std::vector<std::uint32_t> order(grid.sortedOrder().begin(), grid.sortedOrder().end());
  std::vector<std::uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::uint32_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], i);
  std::size_t inCells = 0;
  for (int c = 0; c < NeighborGrid<3>::kColours; ++c)
    for (std::uint32_t block : grid.blocksOfColour(c))
      for (std::uint32_t cell : grid.cellsInBlock(block)) inCells += grid.particlesInCell(cell).size();
  EXPECT_EQ(inCells, x.size());
}

/// The property the in-place parallel sweeps rely on: within one colour, no particle is touched
/// (as the visited particle or as one of its neighbours) by two different blocks.
template <int D>
void expectColourBlocksIndependent(const std::vector<Vec<D>>& x, double h) {
  NeighborGrid<D> grid;
  grid.build(x, h);
  std::size_t blocksSeen = 0;
  for (int colour = 0; colour < NeighborGrid<D>::kColours; ++colour) {
    std::vector<std::int64_t> owner(x.size(), -1);
    for (std::uint32_t block : grid.blocksOfColour(colour)) {
      ++blocksSeen;
      for (std::uint32_t cell : grid.cellsInBlock(block))
        for (std::uint32_t i : grid.particlesInCell(cell)) {
          std::vector<std::uint32_t> touched(grid.neighbors(i).begin(), grid.neighbors(i).end());
          touched.push_back(i);
          for (std::uint32_t t : touched) {
            ASSERT_TRUE(owner[t] == -1 || owner[t] == std::int64_t(block))
                << "particle " << t << " touched by blocks " << owner[t] << " and " << block;
            owner[t] = block;
          }
        }
    }
  }
  EXPECT_GT(blocksSeen, std::size_t(NeighborGrid<D>::kColours));  // enough blocks to mean something
}

TEST(NeighborGrid, SameColourBlocksShareNoParticles3D) {
  expectColourBlocksIndependent<3>(randomPoints<3>(6000, 1.0, 8, 0.0), 0.08);
}
TEST(NeighborGrid, SameColourBlocksShareNoParticles2D) {
  expectColourBlocksIndependent<2>(randomPoints<2>(6000, 1.0, 9, 0.0), 0.03);
}

TEST(NeighborGrid, FarFlungPointsStayExact) {
  // Two clusters very far apart: the grid grows its cells instead of allocating the empty space.
  auto x = randomPoints<3>(1000, 0.5, 6, 0.0);
  for (std::size_t i = 0; i < 500; ++i) x[i][0] += 1e6;
  expectBruteForce<3>(x, 0.1);
}

TEST(NeighborGrid, AnAxisWithNoFiniteCoordinateSpansOneCell) {
  // Every z NaN (a state that diverged along one axis): the grid once sized that axis from an
  // empty range (-inf cells) and threw length_error out of the step. The NaN points have no
  // neighbours; the grid is built and the finite axes' cells hold them.
  auto x = randomPoints<3>(200, 0.5, 9, 0.0);
  for (auto& p : x) p[2] = std::numeric_limits<double>::quiet_NaN();
  NeighborGrid<3> grid;
  ASSERT_NO_THROW(grid.build(x, 0.1));
  for (std::uint32_t i = 0; i < x.size(); ++i) EXPECT_TRUE(grid.neighbors(i).empty()) << i;
  EXPECT_EQ(grid.sortedOrder().size(), x.size());
}

}  // namespace
}  // namespace molten

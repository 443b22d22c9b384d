#include "core/neighbor_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"

namespace molten {
namespace {
constexpr std::size_t kListBlock = 2048;
}

template <int D>
int NeighborGrid<D>::cellCoord(double value, int axis) const {
  double f = (value - origin_[axis]) / cellSize_;
  if (!(f >= 0.0)) f = 0.0;  // also catches NaN: a non-finite particle lands in cell 0, never UB
  const double top = double(dims_[axis] - 1);
  if (f > top) f = top;
  return int(f);
}

template <int D>
void NeighborGrid<D>::build(std::span<const Vec<D>> x, double radius, bool withLists) {
  radius_ = radius;
  binParticles(x);
  if (withLists) buildLists(x);
  else {
    offset_.assign(x.size() + 1, 0);
    index_.clear();
  }
}

template <int D>
void NeighborGrid<D>::binParticles(std::span<const Vec<D>> x) {
  const std::size_t n = x.size();
  Vec<D> lo, hi;
  for (int k = 0; k < D; ++k) {
    lo[k] = std::numeric_limits<double>::max();
    hi[k] = std::numeric_limits<double>::lowest();
  }
  for (const Vec<D>& p : x)
    for (int k = 0; k < D; ++k)
      if (std::isfinite(p[k])) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
  if (n == 0 || lo[0] > hi[0])
    for (int k = 0; k < D; ++k) lo[k] = hi[k] = 0.0;
  origin_ = lo;
  // Dense cells over the bounding box; a sparse, far-flung set gets larger cells (still >= radius,
  // so the +-1 cell search stays exact) rather than an unbounded cell array.
  const double maxCells = std::max<double>(8.0 * double(n), 4096.0);
  cellSize_ = radius_;
  for (int attempt = 0; attempt < 64; ++attempt) {
    double cells = 1.0;
    for (int k = 0; k < D; ++k) cells *= std::floor((hi[k] - lo[k]) / cellSize_) + 1.0;
    if (cells <= maxCells) break;
    cellSize_ *= std::max(1.01, std::pow(cells / maxCells, 1.0 / D));
  }
  std::size_t cellCount = 1;
  for (int k = 0; k < D; ++k) {
    dims_[k] = int(std::floor((hi[k] - lo[k]) / cellSize_)) + 1;
    cellCount *= std::size_t(dims_[k]);
  }
  cellOf_.resize(n);
  parallelFor(0, n, [&](std::size_t i) {
    std::size_t c = 0;
    for (int k = D - 1; k >= 0; --k) c = c * std::size_t(dims_[k]) + std::size_t(cellCoord(x[i][k], k));
    cellOf_[i] = std::uint32_t(c);
  }, 4096);
  // Counting sort (stable): cell populations, prefix sums, scatter.
  cellStart_.assign(cellCount + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cellStart_[cellOf_[i] + 1];
  for (std::size_t c = 0; c < cellCount; ++c) cellStart_[c + 1] += cellStart_[c];
  sorted_.resize(n);
  std::vector<std::uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted_[fill[cellOf_[i]]++] = std::uint32_t(i);
  for (auto& list : colourCells_) list.clear();
  for (std::size_t c = 0; c < cellCount; ++c) {
    if (cellStart_[c] == cellStart_[c + 1]) continue;
    std::size_t rest = c;
    int colour = 0, scale = 1;
    for (int k = 0; k < D; ++k) {
      colour += int(rest % std::size_t(dims_[k])) % 3 * scale;
      rest /= std::size_t(dims_[k]);
      scale *= 3;
    }
    colourCells_[colour].push_back(std::uint32_t(c));
  }
}

template <int D>
void NeighborGrid<D>::buildLists(std::span<const Vec<D>> x) {
  const std::size_t n = x.size();
  const double r2 = radius_ * radius_;
  const std::size_t blocks = (n + kListBlock - 1) / kListBlock;
  blockLists_.resize(blocks);
  offset_.assign(n + 1, 0);
  parallelFor(0, blocks, [&](std::size_t b) {
    std::vector<std::uint32_t>& out = blockLists_[b];
    out.clear();
    const std::size_t end = std::min(n, (b + 1) * kListBlock);
    for (std::size_t i = b * kListBlock; i < end; ++i) {
      int lo[D], hi[D];
      for (int k = 0; k < D; ++k) {
        const int c = cellCoord(x[i][k], k);
        lo[k] = std::max(c - 1, 0);
        hi[k] = std::min(c + 1, dims_[k] - 1);
      }
      const std::size_t before = out.size();
      int at[D];
      for (int k = 0; k < D; ++k) at[k] = lo[k];
      while (true) {
        std::size_t cell = 0;
        for (int k = D - 1; k >= 0; --k) cell = cell * std::size_t(dims_[k]) + std::size_t(at[k]);
        for (std::uint32_t s = cellStart_[cell]; s < cellStart_[cell + 1]; ++s) {
          const std::uint32_t j = sorted_[s];
          if (j != i && squaredNorm(x[j] - x[i]) < r2) out.push_back(j);
        }
        int k = 0;
        while (k < D && ++at[k] > hi[k]) { at[k] = lo[k]; ++k; }
        if (k == D) break;
      }
      offset_[i + 1] = std::uint32_t(out.size() - before);
    }
  }, 1);
  for (std::size_t i = 0; i < n; ++i) offset_[i + 1] += offset_[i];
  index_.resize(offset_[n]);
  parallelFor(0, blocks, [&](std::size_t b) {
    std::copy(blockLists_[b].begin(), blockLists_[b].end(), index_.begin() + offset_[b * kListBlock]);
  }, 1);
}

template class NeighborGrid<2>;
template class NeighborGrid<3>;

}  // namespace molten

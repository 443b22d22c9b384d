#include "core/neighbor_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"

namespace molten {
namespace {
constexpr std::size_t kCellChunk = 64;  // cells per parallel work item of the list build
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
void NeighborGrid<D>::build(std::span<const Vec<D>> x, double radius, std::size_t listed) {
  radius_ = radius;
  binParticles(x);
  if (listed > 0) buildLists(x, std::min(listed, x.size()));
  else {
    chunkLists_.assign(1, {});
    listStart_.assign(x.size(), 0);
    listChunk_.assign(x.size(), 0);
    listCount_.assign(x.size(), 0);
    totalNeighbors_ = 0;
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
  // Dense cells over the bounding box; a sparse, far-flung set gets larger cells (still >= radius,
  // so the +-1 cell search stays exact) rather than an unbounded cell array.
  const double maxCells = std::max<double>(8.0 * double(n), 4096.0);
  // A hair larger than the radius: with cells of exactly h, rounding in (x - origin)/h can put a
  // pair just under h apart two cells apart (caught by the cell-border tests).
  cellSize_ = radius_ * (1.0 + 1e-9);
  for (int attempt = 0; attempt < 64; ++attempt) {
    double cells = 1.0;
    for (int k = 0; k < D; ++k) cells *= std::floor((hi[k] - lo[k]) / cellSize_) + 1.0 + kBlockCells;
    if (cells <= maxCells) break;
    cellSize_ *= std::max(1.01, std::pow(cells / maxCells, 1.0 / D));
  }
  // The origin on a lattice of block widths: two grids of one cell size (the spatial sort's and a
  // model's) then have the same blocks, so particles sorted by one lie block by block in the other.
  const double blockWidth = cellSize_ * kBlockCells;
  std::size_t cellCount = 1;
  for (int k = 0; k < D; ++k) {
    origin_[k] = std::floor(lo[k] / blockWidth) * blockWidth;
    if (!(origin_[k] <= lo[k])) origin_[k] = lo[k];  // huge coordinates: keep every particle >= origin
    blockDims_[k] = int(std::floor((hi[k] - origin_[k]) / blockWidth)) + 1;
    dims_[k] = blockDims_[k] * kBlockCells;
    cellCount *= std::size_t(dims_[k]);
  }
  cellOf_.resize(n);
  parallelFor(0, n, [&](std::size_t i) {
    int c[D];
    for (int k = 0; k < D; ++k) c[k] = cellCoord(x[i][k], k);
    cellOf_[i] = cellIndex(c);
  }, 4096);
  // Counting sort (stable): cell populations, prefix sums, scatter.
  cellStart_.assign(cellCount + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cellStart_[cellOf_[i] + 1];
  for (std::size_t c = 0; c < cellCount; ++c) cellStart_[c + 1] += cellStart_[c];
  sorted_.resize(n);
  std::vector<std::uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted_[fill[cellOf_[i]]++] = std::uint32_t(i);
  occupied_.clear();
  for (std::size_t c = 0; c < cellCount; ++c)
    if (cellStart_[c] != cellStart_[c + 1]) occupied_.push_back(std::uint32_t(c));
  colourBlocks();
}

// Cells are numbered block by block (block-major, then the cell within its block), so each block
// is a contiguous range of cells and the cell-sorted order keeps a block's particles together.
template <int D>
std::uint32_t NeighborGrid<D>::cellIndex(const int (&c)[D]) const {
  std::size_t block = 0, local = 0;
  for (int k = D - 1; k >= 0; --k) {
    block = block * std::size_t(blockDims_[k]) + std::size_t(c[k] / kBlockCells);
    local = local * kBlockCells + std::size_t(c[k] % kBlockCells);
  }
  return std::uint32_t(block * kCellsPerBlock + local);
}

template <int D>
void NeighborGrid<D>::cellCoords(std::uint32_t cell, int (&c)[D]) const {
  std::size_t block = cell / kCellsPerBlock, local = cell % kCellsPerBlock;
  for (int k = 0; k < D; ++k) {
    c[k] = int(block % std::size_t(blockDims_[k])) * kBlockCells + int(local % kBlockCells);
    block /= std::size_t(blockDims_[k]);
    local /= kBlockCells;
  }
}

template <int D>
void NeighborGrid<D>::colourBlocks() {
  std::size_t blocks = 1;
  for (int k = 0; k < D; ++k) blocks *= std::size_t(blockDims_[k]);
  // Non-empty cells ascending are block by block, each block's cells ascending: blockStart_ indexes
  // occupied_ directly.
  blockStart_.assign(blocks + 1, 0);
  for (std::uint32_t cell : occupied_) ++blockStart_[cell / kCellsPerBlock + 1];
  for (std::size_t b = 0; b < blocks; ++b) blockStart_[b + 1] += blockStart_[b];
  for (auto& list : colourBlocks_) list.clear();
  for (std::size_t b = 0; b < blocks; ++b) {
    if (blockStart_[b] == blockStart_[b + 1]) continue;
    std::size_t rest = b;
    int colour = 0;
    for (int k = 0; k < D; ++k) {
      colour |= int(rest % std::size_t(blockDims_[k]) % 2) << k;
      rest /= std::size_t(blockDims_[k]);
    }
    colourBlocks_[colour].push_back(std::uint32_t(b));
  }
}

template <int D>
void NeighborGrid<D>::buildLists(std::span<const Vec<D>> x, std::size_t listed) {
  // Per cell: gather the candidates of the 3^D surrounding cells once into contiguous arrays, then
  // test every particle of the cell against them (a tight loop the compiler vectorises). Lists stay
  // in per-chunk arrays (no second copy: at 1M particles the lists are the largest allocation).
  const std::size_t n = x.size();
  const double r2 = radius_ * radius_;
  const std::size_t cells = occupied_.size();
  const std::size_t chunks = (cells + kCellChunk - 1) / kCellChunk;
  chunkLists_.resize(std::max<std::size_t>(chunks, 1));
  listStart_.assign(n, 0);
  listChunk_.assign(n, 0);
  listCount_.assign(n, 0);
  parallelFor(0, chunks, [&](std::size_t chunk) {
    std::vector<std::uint32_t>& out = chunkLists_[chunk];
    out.clear();
    std::vector<std::uint32_t> candidate;
    std::vector<double> cx[D];
    std::vector<double> d2;
    const std::size_t end = std::min(cells, (chunk + 1) * kCellChunk);
    for (std::size_t c = chunk * kCellChunk; c < end; ++c) {
      const std::uint32_t cell = occupied_[c];
      const auto members = particlesInCell(cell);  // ascending: the listed points first
      if (members.front() >= listed) continue;
      gatherCandidates(x, cell, candidate, cx);
      const std::size_t m = candidate.size();
      d2.resize(m);
      for (std::uint32_t i : members) {
        if (i >= listed) break;
        squaredDistances(cx, x[i], m, d2.data());
        // Branch-free compaction: write every candidate, advance only past the accepted ones.
        const std::size_t start = out.size();
        out.resize(start + m);
        std::uint32_t* dst = out.data() + start;
        std::size_t kept = 0;
        for (std::size_t k = 0; k < m; ++k) {
          dst[kept] = candidate[k];
          kept += std::size_t(d2[k] < r2) & std::size_t(candidate[k] != i);
        }
        out.resize(start + kept);
        listStart_[i] = std::uint32_t(start);
        listChunk_[i] = std::uint32_t(chunk);
        listCount_[i] = std::uint32_t(kept);
      }
    }
  }, 1);
  totalNeighbors_ = 0;
  for (std::size_t c = 0; c < chunks; ++c) totalNeighbors_ += chunkLists_[c].size();
}

/// d2[k] = |c_k - y|^2 over structure-of-arrays candidates (a loop the compiler vectorises).
template <int D>
inline void squaredDistances(const std::vector<double> (&cx)[D], const Vec<D>& y, std::size_t m,
                             double* __restrict d2) {
  const double* __restrict a = cx[0].data();
  const double* __restrict b = cx[1].data();
  if constexpr (D == 3) {
    const double* __restrict c = cx[2].data();
    for (std::size_t k = 0; k < m; ++k) {
      const double e0 = a[k] - y[0], e1 = b[k] - y[1], e2 = c[k] - y[2];
      d2[k] = e0 * e0 + e1 * e1 + e2 * e2;
    }
  } else {
    for (std::size_t k = 0; k < m; ++k) {
      const double e0 = a[k] - y[0], e1 = b[k] - y[1];
      d2[k] = e0 * e0 + e1 * e1;
    }
  }
}

template <int D>
void NeighborGrid<D>::gatherCandidates(std::span<const Vec<D>> x, std::uint32_t cell,
                                       std::vector<std::uint32_t>& candidate,
                                       std::vector<double> (&cx)[D]) const {
  candidate.clear();
  for (auto& c : cx) c.clear();
  int at[D], lo[D], hi[D], c[D];
  cellCoords(cell, c);
  for (int k = 0; k < D; ++k) {
    lo[k] = std::max(c[k] - 1, 0);
    hi[k] = std::min(c[k] + 1, dims_[k] - 1);
    at[k] = lo[k];
  }
  while (true) {
    const std::uint32_t id = cellIndex(at);
    for (std::uint32_t s = cellStart_[id]; s < cellStart_[id + 1]; ++s) {
      const std::uint32_t j = sorted_[s];
      candidate.push_back(j);
      for (int k = 0; k < D; ++k) cx[k].push_back(x[j][k]);
    }
    int k = 0;
    while (k < D && ++at[k] > hi[k]) { at[k] = lo[k]; ++k; }
    if (k == D) break;
  }
}

template class NeighborGrid<2>;
template class NeighborGrid<3>;

}  // namespace molten

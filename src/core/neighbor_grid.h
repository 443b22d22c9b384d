#pragma once
// Uniform-grid neighbour search: cells of size >= radius, counting sort of particles into cells,
// flat neighbour lists, the cell-sorted permutation, and a 2^D colouring of blocks of cells.
// Blocks are kBlockCells cells wide and coloured by the parity of their block coordinates, so two
// particles in different blocks of one colour are more than kBlockCells cells apart: they have no
// common neighbour, and a sweep over one colour may update a particle and its neighbours in place,
// in parallel, race-free and independent of the thread count. (Blocks rather than single cells:
// 2^D compact passes instead of 3^D passes that each stream all particle data.)
// Cells are numbered block by block and the origin sits on a lattice of block widths, so the
// cell-sorted order keeps each block's particles contiguous, also for another grid of the same
// cell size built on other points (the spatial sort against a model's grid).
#include <cassert>
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec.h"

namespace molten {

/// Points as spans, without copying them into one array: all of a, then b[pick[0]], b[pick[1]], ...
template <int D>
struct PointSpans {
  std::span<const Vec<D>> a, b;
  std::span<const std::uint32_t> pick;
  std::size_t size() const { return a.size() + pick.size(); }
  const Vec<D>& operator[](std::size_t m) const { return m < a.size() ? a[m] : b[pick[m - a.size()]]; }
};

template <int D>
class NeighborGrid {
 public:
  static constexpr int kColours = 1 << D;
  static constexpr int kBlockCells = 4;  ///< block width in cells (>= 2 keeps same-colour blocks apart)
  static constexpr std::size_t kCellsPerBlock =
      D == 2 ? kBlockCells * kBlockCells : kBlockCells * kBlockCells * kBlockCells;  ///< kBlockCells^D

  static constexpr std::size_t kAllPoints = ~std::size_t(0);
  /// Order of each list: the candidates' (cells of the 3^D stencil in turn, index order within a
  /// cell), or the same with every j > i ahead of every j < i, so that a pairwise pass reads the
  /// pairs (i, j > i) as a contiguous half list (neighborsAbove).
  enum class ListOrder { Candidates, HigherFirst };
  /// Bins x into cells and builds, for the points i < listed, the lists of all j != i with
  /// |x_i - x_j| < radius (listed = 0: binning only; the other points have empty lists).
  void build(std::span<const Vec<D>> x, double radius, std::size_t listed = kAllPoints,
             ListOrder order = ListOrder::Candidates) {
    build(PointSpans<D>{x, {}, {}}, radius, listed, order);
  }
  /// The same over points given as spans (point m is x[m]).
  void build(const PointSpans<D>& x, double radius, std::size_t listed = kAllPoints,
             ListOrder order = ListOrder::Candidates);

  /// Empty for a point without a list (i >= listed: the per-point list arrays end at listed).
  std::span<const std::uint32_t> neighbors(std::uint32_t i) const {
    if (i >= listCount_.size()) return {};
    return {chunkLists_[listChunk_[i]].data() + listStart_[i], listCount_[i]};
  }
  /// Point i's list as writable words, for a caller done reading it that keeps one value per
  /// neighbour there until the next build (neighbors(i) is then no longer the list).
  std::span<std::uint32_t> listWords(std::uint32_t i) {
    if (i >= listCount_.size()) return {};
    return {chunkLists_[listChunk_[i]].data() + listStart_[i], listCount_[i]};
  }
  /// The neighbours j > i, in list order (built with ListOrder::HigherFirst only).
  std::span<const std::uint32_t> neighborsAbove(std::uint32_t i) const {
    assert(order_ == ListOrder::HigherFirst);
    if (i >= listHigher_.size()) return {};
    return {chunkLists_[listChunk_[i]].data() + listStart_[i], listHigher_[i]};
  }
  std::size_t totalNeighbors() const { return totalNeighbors_; }
  /// Points of the last build.
  std::size_t pointCount() const { return sorted_.size(); }
  ListOrder listOrder() const { return order_; }
  /// Particle indices in cell order (the spatial-sort permutation, stable within a cell).
  std::span<const std::uint32_t> sortedOrder() const { return sorted_; }
  /// Blocks of one colour that hold particles.
  std::span<const std::uint32_t> blocksOfColour(int colour) const { return colourBlocks_[colour]; }
  /// The non-empty cells of a block, ascending.
  std::span<const std::uint32_t> cellsInBlock(std::uint32_t block) const {
    return {occupied_.data() + blockStart_[block], blockStart_[block + 1] - blockStart_[block]};
  }
  /// The particles of a block (its cells' particles, cell by cell: one contiguous range).
  std::span<const std::uint32_t> particlesInBlock(std::uint32_t block) const {
    const auto cells = cellsInBlock(block);
    if (cells.empty()) return {};
    return {sorted_.data() + cellStart_[cells.front()], cellStart_[cells.back() + 1] - cellStart_[cells.front()]};
  }
  /// The particles of a non-empty cell, in index order.
  std::span<const std::uint32_t> particlesInCell(std::uint32_t cell) const {
    return {sorted_.data() + cellStart_[cell], cellStart_[cell + 1] - cellStart_[cell]};
  }
  double cellSize() const { return cellSize_; }
  double radius() const { return radius_; }

 private:
  void binParticles(const PointSpans<D>& x);
  void colourBlocks();
  void buildLists(const PointSpans<D>& x, std::size_t listed, ListOrder order);
  int cellCoord(double value, int axis) const;
  std::uint32_t cellIndex(const int (&c)[D]) const;
  void cellCoords(std::uint32_t cell, int (&c)[D]) const;
  void gatherCandidates(const PointSpans<D>& x, std::uint32_t cell,
                        std::vector<std::uint32_t>& candidate, std::vector<double> (&cx)[D]) const;

  double radius_ = 0.0, cellSize_ = 0.0;
  ListOrder order_ = ListOrder::Candidates;
  Vec<D> origin_{};
  int dims_[D] = {};                       // cells per axis, whole blocks
  int blockDims_[D] = {};
  std::vector<std::uint32_t> cellOf_;      // cell number per particle
  std::vector<std::uint32_t> cellStart_;   // CSR over cells into sorted_
  std::vector<std::uint32_t> sorted_;
  std::vector<std::uint32_t> colourBlocks_[kColours];
  std::vector<std::uint32_t> occupied_;    // non-empty cells, ascending (so block by block)
  std::vector<std::uint32_t> blockStart_;  // CSR over occupied_: the non-empty cells of each block
  // Neighbour lists live in per-chunk arrays (one chunk = a run of cells built by one task);
  // particle i's list is listCount_[i] entries at listStart_[i] of chunk listChunk_[i].
  std::vector<std::vector<std::uint32_t>> chunkLists_;
  std::vector<std::uint32_t> listStart_, listChunk_, listCount_;
  std::vector<std::uint32_t> listHigher_;  // HigherFirst: how many of a list's entries are j > i
  std::size_t totalNeighbors_ = 0;
};

extern template class NeighborGrid<2>;
extern template class NeighborGrid<3>;

}  // namespace molten

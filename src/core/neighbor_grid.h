#pragma once
// Uniform-grid neighbour search: cells of size >= radius, counting sort of particles into cells,
// flat (CSR) neighbour lists, the cell-sorted permutation, and a 3^D colouring of the cells.
// Two particles in cells of the same colour are at least two cells apart, so they have no common
// neighbour: a sweep over one colour may update a particle and its neighbours in place, in
// parallel, race-free and independent of the thread count.
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec.h"

namespace molten {

template <int D>
class NeighborGrid {
 public:
  static constexpr int kColours = D == 2 ? 9 : 27;

  /// Bins x into cells and, if withLists, builds the lists of all j != i with |x_i - x_j| < radius.
  void build(std::span<const Vec<D>> x, double radius, bool withLists = true);

  std::span<const std::uint32_t> neighbors(std::uint32_t i) const {
    return {chunkLists_[listChunk_[i]].data() + listStart_[i], listCount_[i]};
  }
  std::size_t particleCount() const { return listCount_.size(); }
  std::size_t totalNeighbors() const { return totalNeighbors_; }
  /// Particle indices in cell order (the spatial-sort permutation, stable within a cell).
  std::span<const std::uint32_t> sortedOrder() const { return sorted_; }
  /// Non-empty cells of one colour, as cell numbers.
  std::span<const std::uint32_t> cellsOfColour(int colour) const { return colourCells_[colour]; }
  /// The particles of a non-empty cell, in index order.
  std::span<const std::uint32_t> particlesInCell(std::uint32_t cell) const {
    return {sorted_.data() + cellStart_[cell], cellStart_[cell + 1] - cellStart_[cell]};
  }
  double cellSize() const { return cellSize_; }
  double radius() const { return radius_; }

 private:
  void binParticles(std::span<const Vec<D>> x);
  void buildLists(std::span<const Vec<D>> x);
  int cellCoord(double value, int axis) const;
  void gatherCandidates(std::span<const Vec<D>> x, std::uint32_t cell, std::vector<std::uint32_t>& candidate,
                        std::vector<double> (&cx)[D]) const;

  double radius_ = 0.0, cellSize_ = 0.0;
  Vec<D> origin_{};
  int dims_[D] = {};
  std::vector<std::uint32_t> cellOf_;      // cell number per particle
  std::vector<std::uint32_t> cellStart_;   // CSR over cells into sorted_
  std::vector<std::uint32_t> sorted_;
  std::vector<std::uint32_t> colourCells_[kColours];
  std::vector<std::uint32_t> occupied_;    // non-empty cells, ascending
  // Neighbour lists live in per-chunk arrays (one chunk = a run of cells built by one task);
  // particle i's list is listCount_[i] entries at listStart_[i] of chunk listChunk_[i].
  std::vector<std::vector<std::uint32_t>> chunkLists_;
  std::vector<std::uint32_t> listStart_, listChunk_, listCount_;
  std::size_t totalNeighbors_ = 0;
};

extern template class NeighborGrid<2>;
extern template class NeighborGrid<3>;

}  // namespace molten

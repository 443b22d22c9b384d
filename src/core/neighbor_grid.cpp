#include "core/neighbor_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"
#include "core/simd.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace molten {
namespace {
constexpr std::size_t kCellChunk = 64;  // cells per parallel work item of the list build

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

struct Accepted {
  std::size_t above, below;  // entries written to higher and lower
};

/// The candidates closer than sqrt(r2) to point i at y, in candidate order: split, those above i
/// to higher and those below to lower; otherwise all but i to higher. Branch-free compaction:
/// every candidate is written, the cursor advanced past the accepted ones.
template <int D>
Accepted acceptCandidatesBaseline(const std::uint32_t* candidate, const std::vector<double> (&cx)[D], double* d2,
                                  const Vec<D>& y, std::size_t m, double r2, std::uint32_t i, bool split,
                                  std::uint32_t* higher, std::uint32_t* lower) {
  squaredDistances(cx, y, m, d2);
  std::size_t above = 0, below = 0;
  if (split) {
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t j = candidate[k];
      const std::size_t close = std::size_t(d2[k] < r2);
      higher[above] = j;
      lower[below] = j;
      above += close & std::size_t(j > i);
      below += close & std::size_t(j < i);
    }
  } else {
    for (std::size_t k = 0; k < m; ++k) {
      higher[above] = candidate[k];
      above += std::size_t(d2[k] < r2) & std::size_t(candidate[k] != i);
    }
  }
  return {above, below};
}

#if defined(__x86_64__) && defined(__GNUC__)
#define MOLTEN_AVX2_LISTS 1
/// pshufb masks that move the lanes set in a 4-bit mask to the front, in order.
struct CompressTable {
  alignas(16) std::uint8_t shuffle[16][16];
  constexpr CompressTable() : shuffle{} {
    for (int mask = 0; mask < 16; ++mask) {
      int out = 0;
      for (int lane = 0; lane < 4; ++lane) {
        if (!(mask & (1 << lane))) continue;
        for (int byte = 0; byte < 4; ++byte) shuffle[mask][4 * out + byte] = std::uint8_t(4 * lane + byte);
        ++out;
      }
    }
  }
};

/// acceptCandidatesBaseline in 3D with AVX2, 4 candidates at a time: the same squared distances
/// (no FMA, the same order of operations), so the same lists.
__attribute__((target("avx2"))) Accepted acceptCandidatesAvx2(const std::uint32_t* candidate,
                                                               const std::vector<double> (&cx)[3],
                                                               const Vec<3>& y, std::size_t m, double r2,
                                                               std::uint32_t i, bool split,
                                                               std::uint32_t* higher, std::uint32_t* lower) {
  static constexpr CompressTable table;
  const double *a = cx[0].data(), *b = cx[1].data(), *c = cx[2].data();
  const __m256d y0 = _mm256_set1_pd(y[0]), y1 = _mm256_set1_pd(y[1]), y2 = _mm256_set1_pd(y[2]);
  const __m256d limit = _mm256_set1_pd(r2);
  const __m128i sign = _mm_set1_epi32(int(0x80000000u));  // unsigned compares through signed ones
  const __m128i self = _mm_xor_si128(_mm_set1_epi32(int(i)), sign);
  std::size_t above = 0, below = 0, k = 0;
  for (; k + 4 <= m; k += 4) {
    const __m256d e0 = _mm256_sub_pd(_mm256_loadu_pd(a + k), y0);
    const __m256d e1 = _mm256_sub_pd(_mm256_loadu_pd(b + k), y1);
    const __m256d e2 = _mm256_sub_pd(_mm256_loadu_pd(c + k), y2);
    const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(e0, e0), _mm256_mul_pd(e1, e1)), _mm256_mul_pd(e2, e2));
    const int close = _mm256_movemask_pd(_mm256_cmp_pd(d2, limit, _CMP_LT_OQ));
    const __m128i j = _mm_loadu_si128(reinterpret_cast<const __m128i*>(candidate + k));
    const __m128i js = _mm_xor_si128(j, sign);
    const int gt = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(js, self)));
    const int lt = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmplt_epi32(js, self)));
    const int up = close & (split ? gt : (gt | lt)), down = split ? close & lt : 0;
    _mm_storeu_si128(reinterpret_cast<__m128i*>(higher + above),
                     _mm_shuffle_epi8(j, _mm_load_si128(reinterpret_cast<const __m128i*>(table.shuffle[up]))));
    above += std::size_t(__builtin_popcount(unsigned(up)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(lower + below),
                     _mm_shuffle_epi8(j, _mm_load_si128(reinterpret_cast<const __m128i*>(table.shuffle[down]))));
    below += std::size_t(__builtin_popcount(unsigned(down)));
  }
  for (; k < m; ++k) {
    const double e0 = a[k] - y[0], e1 = b[k] - y[1], e2 = c[k] - y[2];
    const std::size_t close = std::size_t(e0 * e0 + e1 * e1 + e2 * e2 < r2);
    const std::uint32_t j = candidate[k];
    higher[above] = j;
    lower[below] = j;
    above += close & std::size_t(split ? j > i : j != i);
    below += close & std::size_t(split && j < i);
  }
  return {above, below};
}

/// acceptCandidatesAvx2 8 candidates at a time, the tail in masked lanes, compressed with
/// vpcompressd. The arithmetic takes explicit round-to-nearest operations: AVX-512 implies FMA,
/// and a contracted multiply-add would round differently from the baseline's squared distances.
__attribute__((target("avx512f,avx512vl"))) Accepted acceptCandidatesAvx512(const std::uint32_t* candidate,
                                                                           const std::vector<double> (&cx)[3],
                                                                           const Vec<3>& y, std::size_t m, double r2,
                                                                           std::uint32_t i, bool split,
                                                                           std::uint32_t* higher, std::uint32_t* lower) {
  constexpr int kRound = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
  const double *a = cx[0].data(), *b = cx[1].data(), *c = cx[2].data();
  const __m512d y0 = _mm512_set1_pd(y[0]), y1 = _mm512_set1_pd(y[1]), y2 = _mm512_set1_pd(y[2]);
  const __m512d limit = _mm512_set1_pd(r2);
  const __m256i self = _mm256_set1_epi32(int(i));
  std::size_t above = 0, below = 0;
  for (std::size_t k = 0; k < m; k += 8) {
    const __mmask8 live = m - k >= 8 ? __mmask8(0xFF) : __mmask8((1u << (m - k)) - 1u);
    const __m512d e0 = _mm512_sub_round_pd(_mm512_maskz_loadu_pd(live, a + k), y0, kRound);
    const __m512d e1 = _mm512_sub_round_pd(_mm512_maskz_loadu_pd(live, b + k), y1, kRound);
    const __m512d e2 = _mm512_sub_round_pd(_mm512_maskz_loadu_pd(live, c + k), y2, kRound);
    const __m512d d2 = _mm512_add_round_pd(
        _mm512_add_round_pd(_mm512_mul_round_pd(e0, e0, kRound), _mm512_mul_round_pd(e1, e1, kRound), kRound),
        _mm512_mul_round_pd(e2, e2, kRound), kRound);
    const __mmask8 close = _mm512_mask_cmp_pd_mask(live, d2, limit, _CMP_LT_OQ);
    const __m256i j = _mm256_maskz_loadu_epi32(live, candidate + k);
    const __mmask8 gt = _mm256_cmpgt_epu32_mask(j, self), lt = _mm256_cmplt_epu32_mask(j, self);
    const __mmask8 up = close & (split ? gt : __mmask8(gt | lt));
    // Compress in registers, then a plain store (a compressing store to memory is slow on some cores).
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(higher + above), _mm256_maskz_compress_epi32(up, j));
    above += std::size_t(__builtin_popcount(unsigned(up)));
    if (split) {
      const __mmask8 down = close & lt;
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(lower + below), _mm256_maskz_compress_epi32(down, j));
      below += std::size_t(__builtin_popcount(unsigned(down)));
    }
  }
  return {above, below};
}
#endif

template <int D>
Accepted acceptCandidates(const std::uint32_t* candidate, const std::vector<double> (&cx)[D], double* d2,
                          const Vec<D>& y, std::size_t m, double r2, std::uint32_t i, bool split,
                          std::uint32_t* higher, std::uint32_t* lower) {
#ifdef MOLTEN_AVX2_LISTS
  if constexpr (D == 3) {
    if (simd::avx512()) return acceptCandidatesAvx512(candidate, cx, y, m, r2, i, split, higher, lower);
    if (simd::avx2()) return acceptCandidatesAvx2(candidate, cx, y, m, r2, i, split, higher, lower);
  }
#endif
  return acceptCandidatesBaseline<D>(candidate, cx, d2, y, m, r2, i, split, higher, lower);
}
}  // namespace

template <int D>
int NeighborGrid<D>::cellCoord(double value, int axis) const {
  double f = (value - origin_[axis]) / cellSize_;
  if (!(f >= 0.0)) f = 0.0;  // also catches NaN: a non-finite particle lands in cell 0, never UB
  const double top = double(dims_[axis] - 1);
  if (f > top) f = top;
  return int(f);
}

template <int D>
void NeighborGrid<D>::build(const PointSpans<D>& x, double radius, std::size_t listed, ListOrder order) {
  radius_ = radius;
  order_ = order;
  binParticles(x);
  if (listed > 0) buildLists(x, std::min(listed, x.size()), order);
  else {
    chunkLists_.assign(1, {});
    listStart_ = {};
    listChunk_ = {};
    listCount_ = {};
    listHigher_ = {};
    totalNeighbors_ = 0;
  }
}

template <int D>
void NeighborGrid<D>::binParticles(const PointSpans<D>& x) {
  const std::size_t n = x.size();
  Vec<D> lo, hi;
  for (int k = 0; k < D; ++k) {
    lo[k] = std::numeric_limits<double>::max();
    hi[k] = std::numeric_limits<double>::lowest();
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Vec<D>& p = x[i];
    for (int k = 0; k < D; ++k)
      if (std::isfinite(p[k])) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
  }
  // An axis with no finite coordinate (no particles, or every one diverged along it) spans 0.
  for (int k = 0; k < D; ++k)
    if (lo[k] > hi[k]) lo[k] = hi[k] = 0.0;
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
void NeighborGrid<D>::buildLists(const PointSpans<D>& x, std::size_t listed, ListOrder order) {
  // Per cell: gather the candidates of the 3^D surrounding cells once into contiguous arrays, then
  // test every particle of the cell against them (a tight loop the compiler vectorises). Lists stay
  // in per-chunk arrays (no second copy: at 1M particles the lists are the largest allocation).
  const double r2 = radius_ * radius_;
  const bool split = order == ListOrder::HigherFirst;
  const std::size_t cells = occupied_.size();
  const std::size_t chunks = (cells + kCellChunk - 1) / kCellChunk;
  chunkLists_.resize(std::max<std::size_t>(chunks, 1));
  // Per-point list arrays for the listed points only (neighbors() of the others is empty).
  listStart_.assign(listed, 0);
  listChunk_.assign(listed, 0);
  listCount_.assign(listed, 0);
  if (split) listHigher_.assign(listed, 0);
  else listHigher_.clear();
  parallelFor(0, chunks, [&](std::size_t chunk) {
    std::vector<std::uint32_t>& out = chunkLists_[chunk];
    out.clear();
    // Per-thread scratch, kept between chunks and builds (no allocation per chunk).
    thread_local std::vector<std::uint32_t> candidate, higher, lower;
    thread_local std::vector<double> cx[D];
    thread_local std::vector<double> d2;
    const std::size_t end = std::min(cells, (chunk + 1) * kCellChunk);
    for (std::size_t c = chunk * kCellChunk; c < end; ++c) {
      const std::uint32_t cell = occupied_[c];
      const auto members = particlesInCell(cell);  // ascending: the listed points first
      if (members.front() >= listed) continue;
      gatherCandidates(x, cell, candidate, cx);
      const std::size_t m = candidate.size();
      d2.resize(m);
      higher.resize(m + 8);  // the vector compactions store 4 or 8 entries at a time
      lower.resize(m + 8);
      for (std::uint32_t i : members) {
        if (i >= listed) break;
        const std::size_t start = out.size();
        const auto [above, below] = acceptCandidates<D>(candidate.data(), cx, d2.data(), x[i], m, r2, i, split,
                                                        higher.data(), lower.data());
        out.insert(out.end(), higher.begin(), higher.begin() + std::ptrdiff_t(above));
        out.insert(out.end(), lower.begin(), lower.begin() + std::ptrdiff_t(below));
        listStart_[i] = std::uint32_t(start);
        listChunk_[i] = std::uint32_t(chunk);
        listCount_[i] = std::uint32_t(above + below);
        if (split) listHigher_[i] = std::uint32_t(above);
      }
    }
    // insert doubles the capacity as the chunk grows: give the overshoot back while it is this
    // chunk's alone (kept, it would stay at its largest build after build).
    if (out.capacity() > out.size() + out.size() / 4 + 1024) out.shrink_to_fit();
  }, 1);
  totalNeighbors_ = 0;
  for (std::size_t c = 0; c < chunks; ++c) totalNeighbors_ += chunkLists_[c].size();
}

// The candidates of the 3^D stencil around a cell, in stencil order and index order within each
// cell, less those farther than the radius from every point of the cell itself: no particle of
// the cell can accept them (the stencil's corners and edges, about a quarter of it when cells are
// one radius wide), so the lists are the same, in the same order, from fewer distance tests.
template <int D>
void NeighborGrid<D>::gatherCandidates(const PointSpans<D>& x, std::uint32_t cell,
                                       std::vector<std::uint32_t>& candidate,
                                       std::vector<double> (&cx)[D]) const {
  int at[D], lo[D], hi[D], c[D];
  cellCoords(cell, c);
  std::size_t total = 0;
  double lower[D], upper[D], margin[D];
  for (int k = 0; k < D; ++k) {
    lo[k] = std::max(c[k] - 1, 0);
    hi[k] = std::min(c[k] + 1, dims_[k] - 1);
    at[k] = lo[k];
    lower[k] = origin_[k] + double(c[k]) * cellSize_;
    upper[k] = origin_[k] + double(c[k] + 1) * cellSize_;
    // cellCoord's rounding can put a point a few ulps outside its cell's faces: widen them.
    margin[k] = 1e-6 * cellSize_ + 1e-12 * (std::abs(lower[k]) + std::abs(upper[k]));
  }
  const double r2 = radius_ * radius_;
  // Upper bound of the candidates: the populations of the stencil's cells.
  {
    int walk[D];
    for (int k = 0; k < D; ++k) walk[k] = lo[k];
    while (true) {
      const std::uint32_t id = cellIndex(walk);
      total += cellStart_[id + 1] - cellStart_[id];
      int k = 0;
      while (k < D && ++walk[k] > hi[k]) { walk[k] = lo[k]; ++k; }
      if (k == D) break;
    }
  }
  candidate.resize(total);
  for (auto& a : cx) a.resize(total);
  std::uint32_t* __restrict out = candidate.data();
  double* __restrict px[D];
  for (int k = 0; k < D; ++k) px[k] = cx[k].data();
  std::size_t m = 0;
  while (true) {
    const std::uint32_t id = cellIndex(at);
    int offAxis = 0;
    for (int k = 0; k < D; ++k) offAxis += int(at[k] != c[k]);
    const std::uint32_t first = cellStart_[id], count = cellStart_[id + 1] - first;
    if (offAxis <= 1) {
      // The cell itself and its face neighbours: nearly all of a face cell is within the radius
      // of the cell's face, so all are kept untested.
      for (std::uint32_t s = first; s < first + count; ++s, ++m) {
        const Vec<D>& p = x[sorted_[s]];
        out[m] = sorted_[s];
        for (int k = 0; k < D; ++k) px[k][m] = p[k];
      }
    } else {
      for (std::uint32_t s = first; s < first + count; ++s) {
        const Vec<D>& p = x[sorted_[s]];
        double d2 = 0.0;
        for (int k = 0; k < D; ++k) {
          const double a = p[k];
          px[k][m] = a;
          // Distance from the cell's (widened) box along axis k; NaN is kept (!(NaN >= r2)).
          const double e = std::max(std::max(lower[k] - a, a - upper[k]) - margin[k], 0.0);
          d2 += e * e;
        }
        out[m] = sorted_[s];
        m += std::size_t(!(d2 >= r2));
      }
    }
    int k = 0;
    while (k < D && ++at[k] > hi[k]) { at[k] = lo[k]; ++k; }
    if (k == D) break;
  }
  candidate.resize(m);
  for (auto& a : cx) a.resize(m);
}

template class NeighborGrid<2>;
template class NeighborGrid<3>;

}  // namespace molten

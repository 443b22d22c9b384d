// Boundary particles of the SPH model (Akinci, Ihmsen, Akinci, Solenthaler & Teschner 2012,
// "Versatile rigid-fluid coupling for incompressible SPH", ACM TOG 31(4)).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/parallel.h"
#include "models/sph.h"

namespace molten {
namespace {

/// Region to sample: the fluid's bounding box grown by the margin, grown to hold every bounded
/// collider; on periodic axes exactly the period. A scene may give the region instead.
template <int D>
void samplingRegion(std::span<const Collider<D>> colliders, std::span<const Vec<D>> fluid,
                    const SphSettings& s, Vec<D>& lo, Vec<D>& hi) {
  for (int k = 0; k < D; ++k) { lo[k] = 1e300; hi[k] = -1e300; }
  for (const Vec<D>& x : fluid)
    for (int k = 0; k < D; ++k) { lo[k] = std::min(lo[k], x[k] - s.boundaryMargin); hi[k] = std::max(hi[k], x[k] + s.boundaryMargin); }
  for (const Collider<D>& c : colliders) {
    if (c.shape == ColliderShape::Plane) continue;
    const double reach = c.radius + s.radius;
    for (int k = 0; k < D; ++k) {
      const double a = std::min(c.point[k], c.shape == ColliderShape::Capsule ? c.pointB[k] : c.point[k]);
      const double b = std::max(c.point[k], c.shape == ColliderShape::Capsule ? c.pointB[k] : c.point[k]);
      lo[k] = std::min(lo[k], a - c.halfExtents[k] - reach);
      hi[k] = std::max(hi[k], b + c.halfExtents[k] + reach);
    }
  }
  for (int k = 0; k < D; ++k) {
    if (s.boundaryRegionSet) { lo[k] = s.boundaryMin[k]; hi[k] = s.boundaryMax[k]; }
    if (s.periodic[k]) { lo[k] = s.periodicMin[k]; hi[k] = s.periodicMax[k]; }
  }
}

/// A box container (an "inside" box at rest): its solid is the box's outside, whose offset surfaces
/// are rounded about the edges and corners, so projecting lattice points onto them would gather the
/// corner samples towards the corner line and leave the fluid's corner particle a softer wall there
/// (through which it can leak). Instead, every lattice
/// point within `layers` layers of the box on each axis it lies beyond is kept, moved on those
/// axes only to the layer centre (l + 1/2) a behind the face: for faces on the lattice, the
/// lattice's own continuation, corners included. Returns false where x is not a sample of it.
template <int D>
bool isBoxContainer(const Collider<D>& c) {
  return c.shape == ColliderShape::Box && c.inside && !c.motion.moved;
}

template <int D>
bool containerLayers(const Collider<D>& c, const Vec<D>& x, double a, int layers, Vec<D>& y) {
  bool beyond = false;
  y = x;
  for (int k = 0; k < D; ++k) {
    const double offset = x[k] - c.point[k], excess = std::abs(offset) - c.halfExtents[k];
    if (excess <= 0.0) continue;
    const double layer = std::floor(excess / a + 1e-6);
    if (layer >= layers) return false;
    beyond = true;
    y[k] = c.point[k] + std::copysign(c.halfExtents[k] + (layer + 0.5) * a, offset);
  }
  return beyond;
}

}  // namespace

// Lattice points of the region inside a collider's solid within h of its surface, projected onto
// the offset surfaces at depth (l + 1/2) spacing: wall layers parallel to the surface, as far
// apart as the fluid's lattice, whatever the shape.
template <int D>
void sampleBoundary(std::span<const Collider<D>> colliders, std::span<const Vec<D>> fluid,
                    const SphSettings& s, SphBoundary<D>& boundary) {
  boundary = SphBoundary<D>{};
  boundary.sampled = true;
  if (colliders.empty()) return;
  Vec<D> lo, hi;
  samplingRegion(colliders, fluid, s, lo, hi);
  const double a = s.particleSpacing;
  int dims[D];
  long total = 1;
  for (int k = 0; k < D; ++k) {
    // On the global lattice (k + 1/2) a, as the emitters fill boxes with corners on it: wall
    // samples then sit mid-layer, away from the bin edges. Periodic axes keep the exact period.
    if (!s.periodic[k]) lo[k] = std::floor(lo[k] / a) * a;
    dims[k] = std::max(1, int(std::floor((hi[k] - lo[k]) / a + 1e-9)));
    total *= dims[k];
  }
  const int layers = std::max(1, int(std::ceil(s.radius / a - 1e-9)));
  for (long cell = 0; cell < total; ++cell) {
    Vec<D> x;
    long rest = cell;
    for (int k = 0; k < D; ++k) {
      x[k] = lo[k] + (double(rest % dims[k]) + 0.5) * a;
      rest /= dims[k];
    }
    // One sample per lattice point, of the collider whose surface is nearest: where solids overlap
    // (two planes at a corner) each would put one there, and the volume cap below would not halve
    // the pair, so the corner would weigh twice and eject the fluid particle next to it.
    std::uint32_t owner = ~std::uint32_t(0);
    double nearest = std::numeric_limits<double>::infinity(), depth = 0.0;
    Vec<D> sample{};
    for (std::uint32_t c = 0; c < colliders.size(); ++c) {
      Vec<D> y;
      const double d = colliders[c].distance(x);
      double behind = 0.0;
      if (isBoxContainer(colliders[c])) {
        if (!containerLayers(colliders[c], x, a, layers, y)) continue;
        behind = -colliders[c].distance(y);
      } else {
        if (!(d <= 0.0)) continue;
        const double layer = std::floor(-d / a + 1e-6);  // bin [l a, (l + 1) a) behind the surface
        if (layer >= layers) continue;
        y = x + colliders[c].outwardNormal(x) * (d + (layer + 0.5) * a);
        behind = (layer + 0.5) * a;
      }
      if (-d < nearest) {
        nearest = -d;
        owner = c;
        sample = y;
        depth = behind;
      }
    }
    if (owner == ~std::uint32_t(0)) continue;
    boundary.x.push_back(sample);
    boundary.collider.push_back(owner);
    boundary.depth.push_back(depth);
  }
}

// Akinci 2012 eq. 4, capped (see below).
template <int D>
void computeBoundaryVolumes(SphBoundary<D>& boundary, const SphSettings& s, const CubicSplineKernel<D>& W) {
  PairBuilder<D> builder;
  builder.withImages(boundary.x, {}, periodicBoxOf<D>(s), W.h);
  builder.grid.build(builder.points, W.h);
  // Akinci's 1 / sum W suits a single sheet; a layer of a multi-layer wall has boundary
  // neighbours on one side only and would come out too large, so it is capped at the volume of
  // the fluid's own lattice, spacing^D / c (exact for planar walls of layers at (l + 1/2) spacing).
  const double lattice = std::pow(s.particleSpacing, D) / latticeKernelSum(W, s.particleSpacing);
  boundary.volume.resize(boundary.x.size());
  parallelFor(0, boundary.x.size(), [&](std::size_t b) {
    double sum = W.W(0.0);
    for (std::uint32_t k : builder.grid.neighbors(std::uint32_t(b))) sum += W.W(norm(builder.points[b] - builder.points[k]));
    boundary.volume[b] = std::min(1.0 / sum, lattice);
  }, 1024);
}

#define MOLTEN_INSTANTIATE_SPH_BOUNDARY(D)                                                                  \
  template void sampleBoundary<D>(std::span<const Collider<D>>, std::span<const Vec<D>>, const SphSettings&, \
                                  SphBoundary<D>&);                                                         \
  template void computeBoundaryVolumes<D>(SphBoundary<D>&, const SphSettings&, const CubicSplineKernel<D>&);

MOLTEN_INSTANTIATE_SPH_BOUNDARY(2)
MOLTEN_INSTANTIATE_SPH_BOUNDARY(3)

}  // namespace molten

// Boundary particles of the SPH model (Akinci, Ihmsen, Akinci, Solenthaler & Teschner 2012,
// "Versatile rigid-fluid coupling for incompressible SPH", ACM TOG 31(4)).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/lattice.h"
#include "core/parallel.h"
#include "models/sph.h"

namespace molten {
namespace {


template <int D>
void emptyBox(Vec<D>& lo, Vec<D>& hi) {
  for (int k = 0; k < D; ++k) { lo[k] = 1e300; hi[k] = -1e300; }
}

template <int D>
void growBox(Vec<D>& lo, Vec<D>& hi, const Vec<D>& a, const Vec<D>& b) {
  for (int k = 0; k < D; ++k) { lo[k] = std::min(lo[k], a[k]); hi[k] = std::max(hi[k], b[k]); }
}

/// Where a collider can have samples: its bounding box grown by the kernel's reach; false where
/// that is not known from its parameters (anywhere for a plane; a mesh's or heightfield's extent
/// lies in its grid).
template <int D>
bool colliderReach(const Collider<D>& c, const SphSettings& s, Vec<D>& lo, Vec<D>& hi) {
  if (c.shape == ColliderShape::Plane || c.shape == ColliderShape::Mesh || c.shape == ColliderShape::Heightfield)
    return false;
  const double reach = c.radius + s.radius;
  for (int k = 0; k < D; ++k) {
    const double a = std::min(c.point[k], c.shape == ColliderShape::Capsule ? c.pointB[k] : c.point[k]);
    const double b = std::max(c.point[k], c.shape == ColliderShape::Capsule ? c.pointB[k] : c.point[k]);
    lo[k] = a - c.halfExtents[k] - reach;
    hi[k] = b + c.halfExtents[k] + reach;
  }
  if (!c.motion.moved) return true;
  // A keyframed body's parameters are its rest pose: the box of its posed corners.
  const Vec<D> restLo = lo, restHi = hi;
  emptyBox(lo, hi);
  for (int corner = 0; corner < (1 << D); ++corner) {
    Vec<D> x;
    for (int k = 0; k < D; ++k) x[k] = (corner >> k) & 1 ? restHi[k] : restLo[k];
    const Vec<D> posed = fromComponents<D>(c.motion.worldFromLocal(toVec3(x)));
    growBox(lo, hi, posed, posed);
  }
  return true;
}

/// Where x lies in a moving body's frame: its rest pose (keyframed), or its offset from the
/// body's point (a constant velocity).
template <int D>
Vec<D> bodyFrameOf(const Collider<D>& c, const Vec<D>& x) {
  if (c.motion.keys.empty()) return x - c.point;
  return fromComponents<D>(c.motion.localFromWorld(toVec3(x)));
}

/// The inverse of bodyFrameOf at the body's present pose.
template <int D>
Vec<D> worldOf(const Collider<D>& c, const Vec<D>& frame) {
  if (c.motion.keys.empty()) return c.point + frame;
  return fromComponents<D>(c.motion.worldFromLocal(toVec3(frame)));
}

/// A moving body sampled whole keeps its first samples, which move with it: sampled again at
/// another pose, the lattice would cut it differently, and the fluid beside it would see its wall
/// jump (a burst of pressure where the body runs through lava).
template <int D>
bool keepsItsSamples(const Collider<D>& c, const SphSettings& s) {
  Vec<D> lo, hi;
  return c.movesDuringRun() && colliderReach(c, s, lo, hi);
}

/// The fluid's bounding box grown by `by` (empty without fluid: lo > hi).
template <int D>
void fluidBox(std::span<const Vec<D>> fluid, double by, Vec<D>& lo, Vec<D>& hi) {
  boundingBox(fluid, lo, hi);
  if (fluid.empty()) return;
  for (int k = 0; k < D; ++k) { lo[k] -= by; hi[k] += by; }
}

/// The box that holds every sample of the colliders at rest: the union of their reaches, or all
/// of space where a plane is among them.
template <int D>
void restingReach(std::span<const Collider<D>> colliders, const SphSettings& s, Vec<D>& lo, Vec<D>& hi) {
  emptyBox(lo, hi);
  for (const Collider<D>& c : colliders) {
    if (c.movesDuringRun()) continue;
    Vec<D> a, b;
    if (c.motion.moved || !colliderReach(c, s, a, b)) {  // a posed shape's box is not in world coordinates
      for (int k = 0; k < D; ++k) { lo[k] = -1e300; hi[k] = 1e300; }
      return;
    }
    growBox(lo, hi, a, b);
  }
}

/// How far from the fluid a wall sample matters: its kernel reaches h, and its volume (Akinci's
/// 1 / sum W over the samples within h of it) needs its own neighbours; a sample lies up to a
/// spacing from the lattice point it came from.
double wallReach(const SphSettings& s) { return 2.0 * (s.radius + s.particleSpacing); }

/// The region to sample: the fluid's bounding box grown by the margin, and the region sampled
/// before (the walls only grow), cut to the reach of the colliders at rest; the whole reach of
/// each moving collider; on periodic axes exactly the period. A scene may give the region instead.
/// The margin is at least twice the reach that boundaryCoversFluid checks, so that the walls are
/// sampled again only after the fluid has travelled a few kernel radii.
template <int D>
void samplingRegion(std::span<const Collider<D>> colliders, std::span<const Vec<D>> fluid, const SphSettings& s,
                    const SphBoundary<D>& before, Vec<D>& lo, Vec<D>& hi) {
  fluidBox(fluid, std::max(s.boundaryMargin, 2.0 * wallReach(s)), lo, hi);
  if (before.sampled && before.regionGrows) growBox(lo, hi, before.regionLo, before.regionHi);
  Vec<D> restLo, restHi;
  restingReach(colliders, s, restLo, restHi);
  for (int k = 0; k < D; ++k) {
    lo[k] = std::max(lo[k], restLo[k]);
    hi[k] = std::min(hi[k], restHi[k]);
  }
  for (const Collider<D>& c : colliders) {
    Vec<D> a, b;
    if (c.movesDuringRun() && colliderReach(c, s, a, b)) growBox(lo, hi, a, b);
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

/// Planes not along an axis and heightfields at rest are sampled on their own surfaces (below):
/// projected onto a tilted surface, the lattice points of a layer cluster and leave gaps (a moire
/// of the lattice), through which the fluid sinks (docs/sph.md, walls).
template <int D>
bool surfaceSampled(const Collider<D>& c) {
  if (c.motion.moved || !c.motion.keys.empty()) return false;
  if (c.shape == ColliderShape::Heightfield) return D == 3;
  if (c.shape != ColliderShape::Plane) return false;
  for (int k = 0; k < D; ++k)
    if (std::abs(std::abs(c.normal[k]) - 1.0) < 1e-12) return false;  // along an axis: on the lattice
  return true;
}

template <int D>
bool inRegion(const Vec<D>& x, const Vec<D>& lo, const Vec<D>& hi) {
  for (int k = 0; k < D; ++k)
    if (x[k] < lo[k] || x[k] > hi[k]) return false;
  return true;
}

/// A tilted plane: a square lattice of the fluid's spacing in the plane, layers at (l + 1/2)
/// spacing behind it, over the part of the region the plane crosses.
template <int D>
void samplePlaneSurface(const Collider<D>& c, std::uint32_t index, const Vec<D>& lo, const Vec<D>& hi, double a,
                        int layers, SphBoundary<D>& boundary) {
  const Vec<D> n = c.normal / norm(c.normal);
  Vec<D> t1{}, t2{};
  if constexpr (D == 2) {
    t1 = Vec<D>{{-n[1], n[0]}};
  } else {
    const Vec3 helper = std::abs(n[2]) < 0.9 ? Vec3{{0, 0, 1}} : Vec3{{1, 0, 0}};
    t1 = cross(n, helper);
    t1 = t1 / norm(t1);
    t2 = cross(n, t1);
  }
  // The plane's own lattice about c.point, around the region's centre: a region grown with the
  // fluid computes the same points bit for bit.
  const Vec<D> middle = (lo + hi) * 0.5;
  const long ci = std::lround(dot(middle - c.point, t1) / a), cj = D == 3 ? std::lround(dot(middle - c.point, t2) / a) : 0;
  const long reach = long(std::ceil(norm(hi - lo) / a)) + 1;
  for (long i = ci - reach; i <= ci + reach; ++i)
    for (long j = (D == 3 ? cj - reach : 0); j <= (D == 3 ? cj + reach : 0); ++j)
      for (int l = 0; l < layers; ++l) {
        const Vec<D> x = c.point + t1 * (double(i) * a) + t2 * (double(j) * a) - n * ((l + 0.5) * a);
        if (!inRegion(x, lo, hi)) continue;
        boundary.x.push_back(x);
        boundary.collider.push_back(index);
        boundary.depth.push_back((l + 0.5) * a);
        boundary.areaScale.push_back(1.0);
      }
}

/// A heightfield: a column under each lattice point (x, y) of the region, the layers at (l + 1/2)
/// spacing along the surface normal. A column carries the surface area a^2 sqrt(1 + |grad h|^2) of
/// its footprint, so its samples get that much more volume (areaScale).
template <int D>
void sampleHeightfieldSurface(const Collider<D>& c, std::uint32_t index, const Vec<D>& lo, const Vec<D>& hi,
                              double a, int layers, SphBoundary<D>& boundary) {
  if constexpr (D == 3) {
    for (double i = std::floor(lo[0] / a); (i + 0.5) * a <= hi[0]; ++i)  // the global lattice (k + 1/2) a
      for (double j = std::floor(lo[1] / a); (j + 0.5) * a <= hi[1]; ++j) {
        const double x = (i + 0.5) * a, y = (j + 0.5) * a;
        const auto g = c.terrain->slope(x, y);
        const double stretch = std::sqrt(1.0 + g[0] * g[0] + g[1] * g[1]);
        const Vec3 n{{-g[0] / stretch, -g[1] / stretch, 1.0 / stretch}}, top{{x, y, c.terrain->height(x, y)}};
        for (int l = 0; l < layers; ++l) {
          const Vec3 p = top - n * ((l + 0.5) * a);
          if (!inRegion(p, lo, hi)) continue;
          boundary.x.push_back(p);
          boundary.collider.push_back(index);
          boundary.depth.push_back((l + 0.5) * a);
          boundary.areaScale.push_back(stretch);
        }
      }
  }
}

/// Lattice points per axis of the blocks that sampleBoundary skips whole.
constexpr int kSkipBlock = 8;

/// Per block of kSkipBlock^D lattice points (x fastest), whether a collider's surface may come
/// within the sampled layers of one of its points. Exact signed distances change by at most the
/// distance moved, so a block whose centre is farther from every surface than its half-diagonal
/// plus the layers cannot hold a sample; a mesh's or a moving heightfield's distance is not
/// exact, and with one of those every block is kept.
template <int D, class Coordinate>
std::vector<std::uint8_t> blocksNearSurfaces(std::span<const Collider<D>> colliders, const int (&dims)[D], int layers,
                                             double a, Coordinate coordinate) {
  int blocks[D];
  std::size_t total = 1;
  for (int k = 0; k < D; ++k) {
    blocks[k] = (dims[k] + kSkipBlock - 1) / kSkipBlock;
    total *= std::size_t(blocks[k]);
  }
  std::vector<std::uint8_t> near(total, 1);
  const bool exact = std::all_of(colliders.begin(), colliders.end(), [](const Collider<D>& c) {
    return surfaceSampled(c) || (c.shape != ColliderShape::Mesh && c.shape != ColliderShape::Heightfield);
  });
  if (!exact) return near;
  // A box container keeps points up to `layers` spacings beyond each face it lies beyond (up to
  // sqrt(D) layers from the box); the others within `layers` of the surface.
  const double reach = std::sqrt(double(D)) * (0.5 * kSkipBlock + layers + 1) * a;
  parallelFor(0, total, [&](std::size_t b) {
    Vec<D> centre;
    std::size_t rest = b;
    for (int k = 0; k < D; ++k) {
      centre[k] = coordinate(k, double(rest % std::size_t(blocks[k])) * kSkipBlock + 0.5 * (kSkipBlock - 1));
      rest /= std::size_t(blocks[k]);
    }
    bool any = false;
    for (const Collider<D>& c : colliders) {
      if (surfaceSampled(c)) continue;
      const double scale = c.shape == ColliderShape::Plane ? norm(c.normal) : 1.0;  // a plane's distance is along its normal
      any = any || std::abs(c.distance(centre)) <= reach * scale;
    }
    near[b] = any;
  }, 256);
  return near;
}

}  // namespace

// Lattice points of the region inside a collider's solid within h of its surface, projected onto
// the offset surfaces at depth (l + 1/2) spacing: wall layers parallel to the surface, as far
// apart as the fluid's lattice, whatever the shape; tilted planes and heightfields on their own
// surfaces (surfaceSampled).
template <int D>
void sampleBoundary(std::span<const Collider<D>> colliders, std::span<const Vec<D>> fluid,
                    const SphSettings& s, SphBoundary<D>& boundary) {
  Vec<D> lo, hi;
  samplingRegion(colliders, fluid, s, boundary, lo, hi);
  // A region of more lattice points than kMaxWallRegionPoints (a particle that diverged and flew
  // off, or one at an infinite position) is not sampled: the walls sampled so far stay.
  if (!(wallRegionPoints(D, lo, hi, s.particleSpacing) <= kMaxWallRegionPoints)) {
    if (!boundary.sampled) {  // none yet: an empty region, which the next sub-step tries to grow
      boundary.sampled = true;
      boundary.regionGrows = !s.boundaryRegionSet;
      emptyBox(boundary.regionLo, boundary.regionHi);
    }
    return;
  }
  SphBoundary<D> kept;  // of the moving bodies that keep their samples (keepsItsSamples)
  std::vector<std::uint8_t> keeps(colliders.size(), 0);
  std::vector<Vec<D>> frames(boundary.x.size());  // the old samples' body frames, where known
  std::vector<std::uint8_t> framed(boundary.x.size(), 0);
  for (std::size_t k = 0; k < boundary.bodyIndex.size() && k < boundary.bodyFrame.size(); ++k)
    if (boundary.bodyIndex[k] < frames.size()) {
      frames[boundary.bodyIndex[k]] = boundary.bodyFrame[k];
      framed[boundary.bodyIndex[k]] = 1;
    }
  for (std::size_t b = 0; boundary.sampled && b < boundary.x.size(); ++b) {
    const std::uint32_t c = boundary.collider[b];
    if (c >= colliders.size() || !keepsItsSamples(colliders[c], s)) continue;
    keeps[c] = 1;
    kept.x.push_back(boundary.x[b]);
    kept.collider.push_back(c);
    kept.depth.push_back(boundary.depth[b]);
    kept.bodyFrame.push_back(framed[b] ? frames[b] : bodyFrameOf(colliders[c], boundary.x[b]));
  }
  boundary = SphBoundary<D>{};
  boundary.sampled = true;
  boundary.regionGrows = !s.boundaryRegionSet;
  boundary.regionLo = lo;
  boundary.regionHi = hi;
  bool empty = colliders.empty();
  for (int k = 0; k < D; ++k) empty = empty || !(lo[k] <= hi[k]);
  if (empty) return;
  const double a = s.particleSpacing;
  int dims[D];
  double first[D];  // the region's first lattice point: an integer on non-periodic axes
  long total = 1;
  for (int k = 0; k < D; ++k) {
    // On the global lattice (k + 1/2) a, as the emitters fill boxes with corners on it: wall
    // samples then sit mid-layer, away from the bin edges, and a region grown with the fluid
    // computes the same points bit for bit. Periodic axes keep the exact period.
    first[k] = s.periodic[k] ? 0.0 : std::floor(lo[k] / a);
    if (!s.periodic[k]) lo[k] = first[k] * a;
    dims[k] = std::max(1, int(std::floor((hi[k] - lo[k]) / a + 1e-9)));
    total *= dims[k];
    if (!s.periodic[k]) {  // the lattice's own extent, which the next sampling grows from
      boundary.regionLo[k] = lo[k];
      boundary.regionHi[k] = lo[k] + dims[k] * a;
    }
  }
  const int layers = std::max(1, int(std::ceil(s.radius / a - 1e-9)));
  const bool latticeSampled = std::any_of(colliders.begin(), colliders.end(), [](const Collider<D>& c) {
    return !surfaceSampled(c);
  });
  auto coordinate = [&](int k, double i) {  // lattice point i on axis k (fractional: between points)
    return s.periodic[k] ? lo[k] + (i + 0.5) * a : (first[k] + i + 0.5) * a;
  };
  const std::vector<std::uint8_t> nearBlocks = latticeSampled ? blocksNearSurfaces(colliders, dims, layers, a, coordinate)
                                                              : std::vector<std::uint8_t>{};
  for (long cell = 0; latticeSampled && cell < total; ++cell) {
    Vec<D> x;
    long rest = cell, block = 0, blockStride = 1;
    for (int k = 0; k < D; ++k) {
      const long i = rest % dims[k];
      x[k] = coordinate(k, double(i));
      block += (i / kSkipBlock) * blockStride;
      blockStride *= (dims[k] + kSkipBlock - 1) / kSkipBlock;
      rest /= dims[k];
    }
    if (!nearBlocks[std::size_t(block)]) continue;
    // One sample per lattice point, of the collider whose surface is nearest: where solids overlap
    // (two planes at a corner) each would put one there, and the volume cap below would not halve
    // the pair, so the corner would weigh twice and eject the fluid particle next to it.
    std::uint32_t owner = ~std::uint32_t(0);
    double nearest = std::numeric_limits<double>::infinity(), depth = 0.0;
    Vec<D> sample{};
    for (std::uint32_t c = 0; c < colliders.size(); ++c) {
      if (surfaceSampled(colliders[c]) || keeps[c]) continue;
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
    if (colliders[owner].movesDuringRun()) {
      boundary.bodyIndex.push_back(std::uint32_t(boundary.x.size()));
      boundary.bodyFrame.push_back(bodyFrameOf(colliders[owner], sample));
    }
    boundary.x.push_back(sample);
    boundary.collider.push_back(owner);
    boundary.depth.push_back(depth);
    boundary.areaScale.push_back(1.0);
  }
  for (std::size_t b = 0; b < kept.x.size(); ++b) {
    boundary.bodyIndex.push_back(std::uint32_t(boundary.x.size()));  // kept samples are of moving bodies
    boundary.bodyFrame.push_back(kept.bodyFrame[b]);
    boundary.x.push_back(kept.x[b]);
    boundary.collider.push_back(kept.collider[b]);
    boundary.depth.push_back(kept.depth[b]);
    boundary.areaScale.push_back(1.0);
  }
  // Surface-sampled colliders; a sample inside another collider's sampled wall is left to that one.
  for (std::uint32_t c = 0; c < colliders.size(); ++c) {
    if (!surfaceSampled(colliders[c])) continue;
    const std::size_t from = boundary.x.size();
    if (colliders[c].shape == ColliderShape::Plane) samplePlaneSurface(colliders[c], c, lo, hi, a, layers, boundary);
    else sampleHeightfieldSurface(colliders[c], c, lo, hi, a, layers, boundary);
    std::size_t keep = from;
    for (std::size_t b = from; b < boundary.x.size(); ++b) {
      bool covered = false;
      for (std::uint32_t o = 0; o < colliders.size() && !covered; ++o)
        if (o != c && (o < c || !surfaceSampled(colliders[o])))  // of two surface-sampled walls the first keeps its samples
          covered = colliders[o].distance(boundary.x[b]) < 0.0 && -colliders[o].distance(boundary.x[b]) < layers * a;
      if (covered) continue;
      boundary.x[keep] = boundary.x[b];
      boundary.collider[keep] = boundary.collider[b];
      boundary.depth[keep] = boundary.depth[b];
      boundary.areaScale[keep] = boundary.areaScale[b];
      ++keep;
    }
    boundary.x.resize(keep);
    boundary.collider.resize(keep);
    boundary.depth.resize(keep);
    boundary.areaScale.resize(keep);
  }
  boundary.bodyIndex.shrink_to_fit();
  boundary.bodyFrame.shrink_to_fit();
  // The samples last the whole run: drop push_back's slack (up to half of each array).
  boundary.x.shrink_to_fit();
  boundary.collider.shrink_to_fit();
  boundary.depth.shrink_to_fit();
  boundary.areaScale.shrink_to_fit();
}

template <int D>
bool boundaryCoversFluid(std::span<const Collider<D>> colliders, std::span<const Vec<D>> fluid,
                         const SphSettings& s, const SphBoundary<D>& boundary) {
  if (!boundary.sampled) return false;
  if (!boundary.regionGrows) return true;
  Vec<D> lo, hi, restLo, restHi;
  fluidBox(fluid, wallReach(s), lo, hi);
  restingReach(colliders, s, restLo, restHi);  // moving colliders are sampled whole
  for (int k = 0; k < D; ++k) {
    lo[k] = std::max(lo[k], restLo[k]);
    hi[k] = std::min(hi[k], restHi[k]);
    if (!(lo[k] <= hi[k])) return true;  // no wall at rest within reach of the fluid
  }
  // Half a spacing of slack: the lattice's extent and the colliders' reach differ by rounding, and
  // wallReach already counts two spacings more than the kernels need.
  const double slack = 0.5 * s.particleSpacing;
  for (int k = 0; k < D; ++k)
    if (!s.periodic[k] && (lo[k] < boundary.regionLo[k] - slack || hi[k] > boundary.regionHi[k] + slack)) return false;
  return true;
}

// A moving body's samples are put, at the start of every sub-step, where the body is at that
// sub-step's end: its pose (the step's end) less its motion over the rest of the step, so they
// move on smoothly within a step and never drift off the body (docs/sph.md, walls).
template <int D>
bool SphBoundary<D>::follow(std::span<const Collider<D>> colliders, double lag) {
  if (bodyIndex.size() != bodyFrame.size() || bodyIndex.empty()) return false;
  for (std::size_t k = 0; k < bodyIndex.size(); ++k) {
    const Collider<D>& c = colliders[collider[bodyIndex[k]]];
    const Vec<D> at = worldOf(c, bodyFrame[k]);
    x[bodyIndex[k]] = at - c.velocityAt(at) * lag;
  }
  return true;
}

template <int D>
void SphBoundary<D>::moveWithoutFrames(std::span<const Collider<D>> colliders, double dt) {
  if (!bodyIndex.empty()) return;
  for (std::size_t b = 0; b < x.size(); ++b)
    if (colliders[collider[b]].movesDuringRun()) x[b] += colliders[collider[b]].velocityAt(x[b]) * dt;
}

// Akinci 2012 eq. 4, capped (see below).
template <int D>
void computeBoundaryVolumes(SphBoundary<D>& boundary, const SphSettings& s, const CubicSplineKernel<D>& W) {
  PairBuilder<D> builder;
  builder.withImages(boundary.x, {}, periodicBoxOf<D>(s), W.h);
  builder.grid.build(builder.points, W.h);
  // Akinci's 1 / sum W suits a single sheet; a layer of a multi-layer wall has boundary
  // neighbours on one side only and would come out too large, so it is capped at the volume of
  // the fluid's own lattice, spacing^D / c (exact for planar walls of layers at (l + 1/2) spacing),
  // times the surface area a heightfield column carries.
  const double lattice = std::pow(s.particleSpacing, D) / latticeKernelSum(W, s.particleSpacing);
  boundary.volume.resize(boundary.x.size());
  parallelFor(0, boundary.x.size(), [&](std::size_t b) {
    double sum = W.W(0.0);
    for (std::uint32_t k : builder.grid.neighbors(std::uint32_t(b))) sum += W.W(norm(builder.points[b] - builder.points[k]));
    const double scale = boundary.areaScale.size() == boundary.x.size() ? boundary.areaScale[b] : 1.0;
    boundary.volume[b] = std::min(1.0 / sum, lattice * scale);
  }, 1024);
  boundary.areaScale = {};  // now in the volumes, and read nowhere else
}

#define MOLTEN_INSTANTIATE_SPH_BOUNDARY(D)                                                                  \
  template void sampleBoundary<D>(std::span<const Collider<D>>, std::span<const Vec<D>>, const SphSettings&, \
                                  SphBoundary<D>&);                                                         \
  template bool boundaryCoversFluid<D>(std::span<const Collider<D>>, std::span<const Vec<D>>, const SphSettings&, \
                                       const SphBoundary<D>&);                                                    \
  template void computeBoundaryVolumes<D>(SphBoundary<D>&, const SphSettings&, const CubicSplineKernel<D>&);

template struct SphBoundary<2>;
template struct SphBoundary<3>;
MOLTEN_INSTANTIATE_SPH_BOUNDARY(2)
MOLTEN_INSTANTIATE_SPH_BOUNDARY(3)

}  // namespace molten

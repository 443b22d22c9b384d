#include "sim/emitters.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <unordered_map>

#include "core/attributes.h"
#include "scene/emitter_regions.h"
#include "scene/vent.h"

namespace molten {
namespace {

/// Occupancy test against existing particles near a region (a small hash grid of cell = spacing).
template <int D>
class Occupancy {
 public:
  Occupancy(const ParticleSet<D>& p, const Vec<D>& centre, double reach, double spacing)
      : x_(p.positions()), cell_(spacing), clearance2_(0.6 * 0.6 * spacing * spacing) {
    for (std::uint32_t i = 0; i < x_.size(); ++i)
      if (squaredNorm(x_[i] - centre) < reach * reach) cells_[key(x_[i])].push_back(i);
  }
  bool occupied(const Vec<D>& y) const {
    long base[D];
    for (int k = 0; k < D; ++k) base[k] = long(std::floor(y[k] / cell_));
    const int span = D == 2 ? 9 : 27;
    for (int n = 0; n < span; ++n) {
      long c[D];
      int rest = n;
      for (int k = 0; k < D; ++k) { c[k] = base[k] + rest % 3 - 1; rest /= 3; }
      auto it = cells_.find(pack(c));
      if (it == cells_.end()) continue;
      for (std::uint32_t i : it->second)
        if (squaredNorm(x_[i] - y) < clearance2_) return true;
    }
    return false;
  }
  void insert(std::uint32_t i) { cells_[key(x_[i])].push_back(i); }
  void rebind(std::span<const Vec<D>> x) { x_ = x; }

 private:
  std::uint64_t key(const Vec<D>& y) const {
    long c[D];
    for (int k = 0; k < D; ++k) c[k] = long(std::floor(y[k] / cell_));
    return pack(c);
  }
  static std::uint64_t pack(const long* c) {
    std::uint64_t h = 0;
    for (int k = 0; k < D; ++k) h = h * 2097152ull + std::uint64_t(c[k] + 1048576) % 2097152ull;
    return h;
  }
  std::span<const Vec<D>> x_;
  double cell_, clearance2_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

/// Uniform in [-1, 1) from a fixed generator (the same sequence on every platform).
inline double symmetricUnit(std::mt19937& rng) { return double(rng()) / 2147483648.0 - 1.0; }

}  // namespace

template <int D>
Emitter<D>::Emitter(const EmitterDesc& desc, double density, float inletId)
    : desc_(desc), mass_(density * std::pow(desc.spacing, D)), inletId_(inletId) {
  if (desc_.kind != EmitterKind::Nozzle && desc_.kind != EmitterKind::Vent) return;
  const bool vent = desc_.kind == EmitterKind::Vent;
  // Disc or ellipse (3D) or segment (2D) of lattice offsets perpendicular to the emission direction.
  const Vec<D> dir = fromComponents<D>(desc_.direction);
  Vec<D> u{}, w{};
  if constexpr (D == 2) {
    u = Vec<D>{{-dir[1], dir[0]}};
  } else {
    const Vec3 d3 = toVec3(dir);
    const Vec3 helper = std::abs(d3[2]) < 0.9 ? Vec3{{0, 0, 1}} : Vec3{{1, 0, 0}};
    Vec3 a = cross(d3, helper);
    a = a / norm(a);
    Vec3 b = cross(d3, a);
    // A vent's first semi-axis follows major_axis, made perpendicular to the direction.
    const Vec3 major = toVec3(fromComponents<D>(desc_.majorAxis));
    if (vent && norm(cross(d3, major)) > 1e-6) {
      b = cross(d3, major);
      b = b / norm(b);
      a = cross(b, d3);
    }
    for (int k = 0; k < D; ++k) { u[k] = a[k]; w[k] = b[k]; }
  }
  const double s = desc_.spacing;
  const double semiB = vent && D == 3 ? desc_.radiusB : desc_.radius;
  const int reachA = int(std::floor(desc_.radius / s)), reachB = D == 3 ? int(std::floor(semiB / s)) : 0;
  for (int a = -reachA; a <= reachA; ++a)
    for (int b = -reachB; b <= reachB; ++b) {
      const bool in = vent ? insideVentOutline(desc_, a * s, b * s)
                           : (double(a) * a + double(b) * b) * s * s <= desc_.radius * desc_.radius;
      if (in) layer_.push_back(u * (a * s) + w * (b * s));
    }
}

template <int D>
double Emitter<D>::particleRate(double time) const {
  if (desc_.kind == EmitterKind::Vent) return ventRate(desc_, time) / std::pow(desc_.spacing, D);
  if (desc_.kind != EmitterKind::Nozzle) return 0.0;
  return desc_.particleRate > 0.0 ? desc_.particleRate : desc_.flowRate / std::pow(desc_.spacing, D);
}

namespace {

}  // namespace

template <int D>
std::vector<Vec<D>> Emitter<D>::candidateFill() const {
  const double s = desc_.spacing;
  Vec<D> lo, hi;
  fillBounds<D>(desc_, lo, hi);
  int count[D];
  for (int k = 0; k < D; ++k) count[k] = std::max(0, int(std::floor((hi[k] - lo[k]) / s + 1e-9)));
  std::mt19937 rng(desc_.seed);
  std::vector<Vec<D>> out;
  int at[D] = {};
  for (int k = 0; k < D; ++k)
    if (count[k] == 0) return out;
  while (true) {
    Vec<D> y;
    for (int k = 0; k < D; ++k) y[k] = lo[k] + (at[k] + 0.5) * s;
    const bool in = insideFill<D>(desc_, y);
    Vec<D> jitter;
    for (int k = 0; k < D; ++k) jitter[k] = desc_.jitter * s * symmetricUnit(rng);
    if (in) out.push_back(y + jitter);
    int k = 0;
    while (k < D && ++at[k] >= count[k]) { at[k] = 0; ++k; }
    if (k == D) break;
  }
  return out;
}

template <int D>
double Emitter<D>::shortfallVolume() const {
  const double lag = desc_.kind == EmitterKind::Nozzle || desc_.kind == EmitterKind::Vent ? double(layer_.size()) : 0.0;
  return std::max(0.0, requested_ - double(emitted_) - lag) * std::pow(desc_.spacing, D);
}

namespace {

template <int D>
bool insideAnySolid(const Vec<D>& y, std::span<const Collider<D>> solids) {
  for (const Collider<D>& c : solids)
    if (c.distance(y) < 0.0) return true;
  return false;
}

}  // namespace

template <int D>
std::vector<std::size_t> Emitter<D>::pointsInsideSolids(std::span<const Collider<D>> solids) const {
  std::vector<std::size_t> inside(solids.size(), 0);
  if (desc_.kind == EmitterKind::Nozzle || desc_.kind == EmitterKind::Vent) return inside;
  for (const Vec<D>& y : candidateFill())
    for (std::size_t c = 0; c < solids.size(); ++c) inside[c] += solids[c].distance(y) < 0.0;
  return inside;
}

template <int D>
std::size_t Emitter<D>::fill(ParticleSet<D>& particles, std::span<const Collider<D>> solids) {
  filled_ = true;
  std::vector<Vec<D>> points = candidateFill();
  std::erase_if(points, [&](const Vec<D>& y) { return insideAnySolid<D>(y, solids); });
  requested_ = double(points.size());
  if (points.empty()) return 0;
  Vec<D> centre{};
  for (const Vec<D>& y : points) centre += y / double(points.size());
  double reach = 0.0;
  for (const Vec<D>& y : points) reach = std::max(reach, norm(y - centre));
  particles.reserve(particles.size() + points.size());  // before the occupancy takes its view of x
  Occupancy<D> occupancy(particles, centre, reach + 2.0 * desc_.spacing, desc_.spacing);
  const bool checkOthers = !particles.empty();
  std::size_t added = 0;
  for (const Vec<D>& y : points) {
    if (checkOthers && occupancy.occupied(y)) continue;
    particles.add(y, fromComponents<D>(desc_.velocity), mass_);
    ++added;
  }
  return added;
}

template <int D>
std::size_t Emitter<D>::emitLayer(ParticleSet<D>& particles, std::size_t wanted, double time, double downstream) {
  const Vec<D> dir = fromComponents<D>(desc_.direction);
  const Vec<D> c = fromComponents<D>(desc_.center) + dir * downstream;
  const bool vent = desc_.kind == EmitterKind::Vent;
  const double speed = vent ? ventSpeed(desc_, D, time) : desc_.speed;
  const bool heat = desc_.temperature.has_value();
  if (heat) particles.addAttribute(kTemperature, float(*desc_.temperature));
  if (vent) particles.addAttribute(kInlet, 0.0f);
  Occupancy<D> occupancy(particles, c, desc_.radius + 2.0 * desc_.spacing, desc_.spacing);
  std::mt19937 rng(desc_.seed * 7919u + layerCounter_++);
  std::size_t added = 0;
  for (const Vec<D>& offset : layer_) {
    if (added == wanted) break;
    Vec<D> jitter;
    for (int k = 0; k < D; ++k) jitter[k] = 0.05 * desc_.spacing * symmetricUnit(rng);
    const Vec<D> y = c + offset + jitter;
    if (occupancy.occupied(y)) continue;
    const std::uint32_t i = particles.add(y, dir * speed, mass_);
    if (heat) particles.attribute(kTemperature)[i] = float(*desc_.temperature);
    if (vent) particles.attribute(kInlet)[i] = inletId_;
    occupancy.rebind(particles.positions());
    occupancy.insert(i);
    ++added;
  }
  return added;
}

template <int D>
void Emitter<D>::driveInlet(ParticleSet<D>& particles, double speed) const {
  auto inlet = particles.attribute(kInlet);
  if (inlet.empty()) return;
  const Vec<D> dir = fromComponents<D>(desc_.direction), c = fromComponents<D>(desc_.center);
  const auto x = particles.positions();
  auto v = particles.velocities();
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (inlet[i] != inletId_) continue;
    // Released into the flow two spacings out, or all at once when the vent stops pushing.
    if (speed <= 0.0 || dot(x[i] - c, dir) > kInletDepth * desc_.spacing) inlet[i] = 0.0f;
    else v[i] = dir * speed;
  }
}

template <int D>
std::size_t Emitter<D>::emit(ParticleSet<D>& particles, double time, double dt, std::span<const Collider<D>> solids) {
  if (desc_.kind != EmitterKind::Nozzle && desc_.kind != EmitterKind::Vent) {
    if (filled_) return 0;
    const std::size_t n = fill(particles, solids);
    emitted_ += n;
    return n;
  }
  const bool vent = desc_.kind == EmitterKind::Vent;
  const double active = std::max(0.0, std::min(time + dt, desc_.stop) - std::max(time, desc_.start));
  if (active <= 0.0 || layer_.empty()) {
    if (vent) driveInlet(particles, 0.0);  // a vent that stopped lets its last lava go
    return 0;
  }
  // Owed particles accumulate at the rate; a layer goes out when a whole one is due. What the
  // occupancy test refuses stays owed (capped at two layers so a blocked vent does not burst).
  const double mid = std::max(time, desc_.start) + 0.5 * active;  // midpoint rule: exact for linear keys
  // Several layers due in one step go out together, one spacing apart along the jet (the earlier
  // ones farther out, where they would have travelled), so the rate holds at any step size. The
  // layer at the opening goes first: when it is blocked, nothing leaves.
  const double layer = double(layer_.size()), due = particleRate(mid) * active;
  requested_ += due;
  if (vent) driveInlet(particles, ventSpeed(desc_, D, mid));
  const double owedBefore = owed_;
  owed_ = std::min(owed_ + due, (std::ceil(due / layer) + 1.0) * layer);
  std::size_t total = 0;
  const int layers = int(std::floor(owed_ / layer + 1e-9));
  // The newest layer fell due part-way through the step, when the owed count reached layers *
  // layer: it goes out that far behind the opening (at most a spacing), so that the step's motion
  // brings it where it would be had it left then, and layers leave one spacing apart (put at the
  // opening, they left whole steps apart, as close as the occupancy's 0.6 spacings).
  const double speed = vent ? ventSpeed(desc_, D, mid) : desc_.speed;
  const double late = due > 0.0 ? std::clamp((double(layers) * layer - owedBefore) / due, 0.0, 1.0) * active : 0.0;
  const double behind = std::min(speed * late, desc_.spacing);
  for (int k = 0; k < layers; ++k) {
    const std::size_t n = emitLayer(particles, layer_.size(), mid, k * desc_.spacing - behind);
    owed_ -= double(n);
    total += n;
    if (n < layer_.size()) break;
  }
  emitted_ += total;
  return total;
}

template <int D>
void placeVentOnSurface(EmitterDesc& e, const std::vector<Collider<D>>& colliders) {
  if (e.kind != EmitterKind::Vent || e.surface.empty()) return;
  for (const Collider<D>& c : colliders) {
    if (c.name != e.surface) continue;
    Vec<D> x = fromComponents<D>(Vec3{{e.center[0], e.center[1], e.center[2]}});
    for (int pass = 0; pass < 16; ++pass)  // Newton steps on distance = spacing (exact for planes)
      x -= c.outwardNormal(x) * (c.distance(x) - e.spacing);
    for (int k = 0; k < D; ++k) e.center[k] = x[k];
    if (e.directionFromSurface) {
      const Vec<D> n = c.outwardNormal(x);
      for (int k = 0; k < D; ++k) e.direction[k] = n[k];
    }
    return;
  }
}

template void placeVentOnSurface<2>(EmitterDesc&, const std::vector<Collider<2>>&);
template void placeVentOnSurface<3>(EmitterDesc&, const std::vector<Collider<3>>&);

template class Emitter<2>;
template class Emitter<3>;

}  // namespace molten

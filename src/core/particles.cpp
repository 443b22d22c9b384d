#include "core/particles.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "core/attributes.h"
#include "core/parallel.h"

namespace molten {

std::ptrdiff_t SpringStore::find(std::uint32_t i, std::uint32_t j) const {
  const std::uint64_t k = makeKey(i, j);
  auto it = std::lower_bound(key.begin(), key.end(), k);
  if (it == key.end() || *it != k) return -1;
  return it - key.begin();
}

void SpringStore::remap(std::span<const std::uint32_t> newFromOld) {
  constexpr std::uint32_t kRemoved = 0xffffffffu;
  std::vector<std::pair<std::uint64_t, double>> kept;
  kept.reserve(key.size());
  for (std::size_t s = 0; s < key.size(); ++s) {
    std::uint32_t a = newFromOld[first(key[s])], b = newFromOld[second(key[s])];
    if (a == kRemoved || b == kRemoved) continue;
    if (a > b) std::swap(a, b);
    kept.emplace_back(makeKey(a, b), restLength[s]);
  }
  std::sort(kept.begin(), kept.end());
  key.resize(kept.size());
  restLength.resize(kept.size());
  for (std::size_t s = 0; s < kept.size(); ++s) {
    key[s] = kept[s].first;
    restLength[s] = kept[s].second;
  }
}

template <int D>
std::uint32_t ParticleSet<D>::add(const Vec<D>& x, const Vec<D>& v, double mass) {
  return addWithId(x, v, mass, nextId_);
}

template <int D>
std::uint32_t ParticleSet<D>::addWithId(const Vec<D>& x, const Vec<D>& v, double mass,
                                        std::uint32_t id) {
  ++layoutVersion_;
  position_.push_back(x);
  velocity_.push_back(v);
  if (keepPrevious_) previous_.push_back(x);
  mass_.push_back(mass);
  age_.push_back(0.0f);
  id_.push_back(id);
  nextId_ = std::max(nextId_, id + 1);
  for (Attribute& a : attributes_) a.values.push_back(a.defaultValue);
  return static_cast<std::uint32_t>(position_.size() - 1);
}

template <int D>
void ParticleSet<D>::reserve(std::size_t n) {
  position_.reserve(n);
  velocity_.reserve(n);
  if (keepPrevious_) previous_.reserve(n);
  mass_.reserve(n);
  age_.reserve(n);
  id_.reserve(n);
  for (Attribute& a : attributes_) a.values.reserve(n);
}

template <int D>
std::span<float> ParticleSet<D>::addAttribute(std::string_view name, float defaultValue) {
  for (Attribute& a : attributes_)
    if (a.name == name) return a.values;
  attributes_.push_back(Attribute{std::string(name), std::vector<float>(size(), defaultValue),
                                  defaultValue});
  return attributes_.back().values;
}

template <int D>
std::span<float> ParticleSet<D>::attribute(std::string_view name) {
  for (Attribute& a : attributes_)
    if (a.name == name) return a.values;
  return {};
}

template <int D>
std::span<const float> ParticleSet<D>::attribute(std::string_view name) const {
  for (const Attribute& a : attributes_)
    if (a.name == name) return a.values;
  return {};
}

template <int D>
template <class T>
void ParticleSet<D>::gather(std::vector<T>& a, std::span<const std::uint32_t> order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}

template <int D>
void ParticleSet<D>::keepPreviousPositions(bool keep) {
  keepPrevious_ = keep;
  if (keep && previous_.size() != position_.size()) previous_ = position_;
  if (!keep) std::vector<Vec<D>>().swap(previous_);
}

template <int D>
void ParticleSet<D>::reorder(std::span<const std::uint32_t> order, std::span<const std::uint32_t> newFromOld) {
  ++layoutVersion_;
  gather(position_, order);
  gather(velocity_, order);
  if (keepPrevious_) gather(previous_, order);
  gather(mass_, order);
  gather(age_, order);
  gather(id_, order);
  for (Attribute& a : attributes_) gather(a.values, order);
  if (springs_.size() > 0) springs_.remap(newFromOld);
}

template <int D>
void ParticleSet<D>::permute(std::span<const std::uint32_t> order) {
  std::vector<std::uint32_t> newFromOld(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) newFromOld[order[k]] = std::uint32_t(k);
  reorder(order, newFromOld);
}

template <int D>
void ParticleSet<D>::removeIf(std::span<const std::uint8_t> remove) {
  std::vector<std::uint32_t> order;
  order.reserve(size());
  std::vector<std::uint32_t> newFromOld(size(), kRemoved);
  for (std::uint32_t i = 0; i < size(); ++i) {
    if (remove[i]) continue;
    newFromOld[i] = std::uint32_t(order.size());
    order.push_back(i);
  }
  if (order.size() != size()) reorder(order, newFromOld);
}

template <int D>
Vec<D> linearMomentum(const ParticleSet<D>& p) {
  Vec<D> P{};
  for (std::size_t i = 0; i < p.size(); ++i) P += p.velocities()[i] * p.masses()[i];
  return P;
}

template <int D>
Vec3 angularMomentum(const ParticleSet<D>& p) {
  Vec3 L{};
  for (std::size_t i = 0; i < p.size(); ++i)
    L += cross(toVec3(p.positions()[i]), toVec3(p.velocities()[i])) * p.masses()[i];
  return L;
}

template <int D>
std::uint64_t stateHash(const ParticleSet<D>& particles) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) {
      h ^= p[k];
      h *= 1099511628211ull;
    }
  };
  for (const Vec<D>& x : particles.positions()) mix(x.c, sizeof(x.c));
  for (const Vec<D>& v : particles.velocities()) mix(v.c, sizeof(v.c));
  return h;
}

namespace {
template <class T, class IsFinite>
std::size_t countNonFinite(std::span<const T> values, IsFinite&& finite) {
  return parallelSum<std::size_t>(values.size(), 0, [&](std::size_t i) { return finite(values[i]) ? 0 : 1; });
}
}  // namespace

template <int D>
NonFiniteReport findNonFinite(const ParticleSet<D>& particles) {
  auto vec = [](const Vec<D>& x) { return isFinite(x); };
  auto scalar = [](auto x) { return std::isfinite(x); };
  if (std::size_t n = countNonFinite(particles.positions(), vec)) return {"position", n};
  if (std::size_t n = countNonFinite(particles.velocities(), vec)) return {"velocity", n};
  if (std::size_t n = countNonFinite(particles.masses(), scalar)) return {"mass", n};
  if (std::size_t n = countNonFinite(particles.ages(), scalar)) return {"age", n};
  for (const Attribute& a : particles.attributes())
    if (std::size_t n = countNonFinite(std::span<const float>(a.values), scalar)) return {a.name, n};
  return {};
}

namespace {
inline bool solid(float state) { return state >= 0.5f; }

/// Whether particle i is prescribed (solid or inlet); the spans may be empty (no such attribute).
inline bool prescribed(std::span<const float> state, std::span<const float> inlet, std::size_t i) {
  return (!state.empty() && solid(state[i])) || (!inlet.empty() && inlet[i] >= 0.5f);
}
}  // namespace

template <int D>
void movePrescribedLast(const ParticleSet<D>& particles, std::vector<std::uint32_t>& order) {
  const auto state = particles.attribute(kState), inlet = particles.attribute(kInlet);
  if (state.empty() && inlet.empty()) return;
  std::stable_partition(order.begin(), order.end(), [&](std::uint32_t k) { return !prescribed(state, inlet, k); });
}

template <int D>
std::size_t freePrefix(const ParticleSet<D>& particles) {
  const auto state = particles.attribute(kState), inlet = particles.attribute(kInlet);
  std::size_t i = 0;
  while (i < particles.size() && !prescribed(state, inlet, i)) ++i;
  return i;
}

template <int D>
std::size_t freeCount(const ParticleSet<D>& particles) {
  const auto state = particles.attribute(kState), inlet = particles.attribute(kInlet);
  std::size_t n = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) n += !prescribed(state, inlet, i);
  return n;
}

template <int D>
std::size_t moltenCount(const ParticleSet<D>& particles) {
  const auto state = particles.attribute(kState);
  if (state.empty()) return particles.size();
  return std::size_t(std::count_if(state.begin(), state.end(), [](float s) { return !solid(s); }));
}

template class ParticleSet<2>;
template class ParticleSet<3>;
template std::uint64_t stateHash(const ParticleSet<2>&);
template Vec<2> linearMomentum(const ParticleSet<2>&);
template Vec<3> linearMomentum(const ParticleSet<3>&);
template Vec3 angularMomentum(const ParticleSet<2>&);
template Vec3 angularMomentum(const ParticleSet<3>&);
template std::uint64_t stateHash(const ParticleSet<3>&);
template NonFiniteReport findNonFinite(const ParticleSet<2>&);
template NonFiniteReport findNonFinite(const ParticleSet<3>&);
template void movePrescribedLast(const ParticleSet<2>&, std::vector<std::uint32_t>&);
template void movePrescribedLast(const ParticleSet<3>&, std::vector<std::uint32_t>&);
template std::size_t freePrefix(const ParticleSet<2>&);
template std::size_t freePrefix(const ParticleSet<3>&);
template std::size_t freeCount(const ParticleSet<2>&);
template std::size_t freeCount(const ParticleSet<3>&);
template std::size_t moltenCount(const ParticleSet<2>&);
template std::size_t moltenCount(const ParticleSet<3>&);

}  // namespace molten

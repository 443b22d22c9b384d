#pragma once
// ParticleSet: the one owner of per-particle state, stored as separate arrays (SoA).
// Every reorder (spatial sort) and removal happens here, for every array at once, including the
// extra scalar attributes that models add (temperature, viscosity, ...) and the spring pair store.
#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/vec.h"

namespace molten {

/// Pair store for Clavet springs: pairs (i < j) by particle index, sorted by (i, j).
struct SpringStore {
  std::vector<std::uint64_t> key;   ///< (uint64(i) << 32) | j, sorted ascending
  std::vector<double> restLength;   ///< L_ij, scene length units

  static std::uint64_t makeKey(std::uint32_t i, std::uint32_t j) {
    return (std::uint64_t(i) << 32) | std::uint64_t(j);
  }
  static std::uint32_t first(std::uint64_t k) { return std::uint32_t(k >> 32); }
  static std::uint32_t second(std::uint64_t k) { return std::uint32_t(k & 0xffffffffu); }
  std::size_t size() const { return key.size(); }
  /// Index of the spring (i, j) with i < j, or -1.
  std::ptrdiff_t find(std::uint32_t i, std::uint32_t j) const;
  /// Rewrites indices through newFromOld (entries equal to kRemoved drop the spring), re-sorts.
  void remap(std::span<const std::uint32_t> newFromOld);
  void clear() { key.clear(); restLength.clear(); }
};

/// A named per-particle scalar attribute added by a model or material (written to caches).
struct Attribute {
  std::string name;
  std::vector<float> values;
  float defaultValue = 0.0f;
};

template <int D>
class ParticleSet {
 public:
  static constexpr std::uint32_t kRemoved = 0xffffffffu;

  std::size_t size() const { return position_.size(); }
  bool empty() const { return position_.empty(); }

  /// Appends a particle with a fresh id; attributes take their defaults. Returns its index.
  std::uint32_t add(const Vec<D>& x, const Vec<D>& v, double mass);
  void reserve(std::size_t n);

  std::span<Vec<D>> positions() { return position_; }
  std::span<const Vec<D>> positions() const { return position_; }
  std::span<Vec<D>> velocities() { return velocity_; }
  std::span<const Vec<D>> velocities() const { return velocity_; }
  /// The positions at the start of the step, for prediction-relaxation models (Clavet): empty
  /// unless kept (keepPreviousPositions).
  std::span<Vec<D>> previousPositions() { return previous_; }
  std::span<const Vec<D>> previousPositions() const { return previous_; }
  std::span<double> masses() { return mass_; }
  std::span<const double> masses() const { return mass_; }
  std::span<float> ages() { return age_; }                 ///< seconds since emission
  std::span<const float> ages() const { return age_; }
  std::span<const std::uint32_t> ids() const { return id_; }

  /// Whether previous positions are kept (default: yes). Off, they take no memory (24 B a
  /// particle in 3D); turned on, they start at the positions.
  void keepPreviousPositions(bool keep);
  bool keepsPreviousPositions() const { return keepPrevious_; }

  /// Adds (or returns) a scalar attribute, filled with defaultValue for existing particles.
  std::span<float> addAttribute(std::string_view name, float defaultValue);
  /// The attribute's values, or an empty span if it does not exist.
  std::span<float> attribute(std::string_view name);
  std::span<const float> attribute(std::string_view name) const;
  const std::vector<Attribute>& attributes() const { return attributes_; }

  SpringStore& springs() { return springs_; }
  const SpringStore& springs() const { return springs_; }

  /// Reorders every array so that new index k holds old particle order[k] (a full permutation).
  void permute(std::span<const std::uint32_t> order);
  /// Removes the particles whose flag is nonzero, keeping the order of the others.
  void removeIf(std::span<const std::uint8_t> remove);

  std::uint32_t nextId() const { return nextId_; }
  /// Ids below next are taken (checkpoints restore the counter past removed particles).
  void reserveIds(std::uint32_t next) { nextId_ = std::max(nextId_, next); }
  /// Changes whenever particles are added, removed or reordered: index-based caches (neighbour
  /// lists) built at another version are stale.
  std::uint64_t layoutVersion() const { return layoutVersion_; }
  /// Restores a particle with a given id (for caches and checkpoints).
  std::uint32_t addWithId(const Vec<D>& x, const Vec<D>& v, double mass, std::uint32_t id);

 private:
  template <class T>
  static void gather(std::vector<T>& a, std::span<const std::uint32_t> order);
  /// Keeps old particle order[k] at k in every array; springs follow through newFromOld.
  void reorder(std::span<const std::uint32_t> order, std::span<const std::uint32_t> newFromOld);

  std::vector<Vec<D>> position_, velocity_, previous_;
  std::vector<double> mass_;
  std::vector<float> age_;
  std::vector<std::uint32_t> id_;
  std::vector<Attribute> attributes_;
  SpringStore springs_;
  std::uint32_t nextId_ = 0;
  std::uint64_t layoutVersion_ = 0;
  bool keepPrevious_ = true;
};

extern template class ParticleSet<2>;
extern template class ParticleSet<3>;

/// Total linear momentum sum m v, and angular momentum sum m x×v about the origin (2D: embedded in
/// 3D, only z nonzero): the conservation diagnostics.
template <int D>
Vec<D> linearMomentum(const ParticleSet<D>& particles);
template <int D>
Vec3 angularMomentum(const ParticleSet<D>& particles);

/// The first particle array that holds a NaN or an infinity: "position", "velocity", "mass", "age"
/// or an attribute's name, and how many particles it affects there (attribute empty: all finite).
struct NonFiniteReport {
  std::string attribute;
  std::size_t count = 0;
  explicit operator bool() const { return count > 0; }
};
template <int D>
NonFiniteReport findNonFinite(const ParticleSet<D>& particles);

/// Particles a model's solve does not move: solid ("state" 1, static) or in a vent's inflow zone
/// ("inlet" 1, moved at the exit velocity). Stably partitions `order` (new k = old order[k]) so that
/// they come after the free ones, for models that treat them as walls (SPH).
template <int D>
void movePrescribedLast(const ParticleSet<D>& particles, std::vector<std::uint32_t>& order);
/// The number of free particles (neither solid nor inlet) before the first prescribed one.
template <int D>
std::size_t freePrefix(const ParticleSet<D>& particles);
/// The number of free particles.
template <int D>
std::size_t freeCount(const ParticleSet<D>& particles);
/// The number of molten particles (not "state" 1; all of them without a "state").
template <int D>
std::size_t moltenCount(const ParticleSet<D>& particles);

/// Order-sensitive 64-bit FNV-1a hash of positions and velocities (the determinism check).
template <int D>
std::uint64_t stateHash(const ParticleSet<D>& particles);

}  // namespace molten

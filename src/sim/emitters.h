#pragma once
// Emitters: lattice fills of a box, sphere or cylinder at t = 0, and nozzles/vents that emit disc layers of
// particles at a rate. No emitter places a particle into occupied space.
#include <cmath>
#include <vector>

#include "core/collider.h"
#include "core/particles.h"
#include "scene/scene.h"

namespace molten {

/// Moves a vent with a "surface" onto that collider: the centre is projected to one particle
/// spacing above the surface along its normal, and the direction becomes the normal if not given.
template <int D>
void placeVentOnSurface(EmitterDesc& e, const std::vector<Collider<D>>& colliders);
template <int D>
class Emitter {
 public:
  /// inletId: this vent's mark in the "inlet" attribute (distinct per vent of a simulation, > 0).
  Emitter(const EmitterDesc& desc, double density, float inletId = 1.0f);

  /// Emits what is due in [time, time + dt). Returns the number of particles added. A fill leaves
  /// out the lattice points inside a solid collider (they would be thrown out at the first step).
  std::size_t emit(ParticleSet<D>& particles, double time, double dt, std::span<const Collider<D>> solids = {});
  /// A fill's lattice points inside each of the colliders (the fill leaves them out), by collider.
  std::vector<std::size_t> pointsInsideSolids(std::span<const Collider<D>> solids) const;
  const EmitterDesc& desc() const { return desc_; }
  std::size_t emitted() const { return emitted_; }
  /// Volume of the particles emitted so far (spacing^D each), m^3 (m^2 in 2D).
  double emittedVolume() const { return double(emitted_) * std::pow(desc_.spacing, D); }
  /// Volume asked for so far: a fill's lattice points, a vent's or nozzle's integral of its rate.
  double requestedVolume() const { return requested_ * std::pow(desc_.spacing, D); }
  /// Volume owed and not emitted beyond the normal lag of one layer (vents and nozzles queue what
  /// is due until a whole layer is; what occupied space refused or the cap dropped counts here).
  double shortfallVolume() const;
  /// Particles per second this emitter asks for at a time (0 for fills; vents follow rate keys).
  double particleRate(double time = 0.0) const;
  /// Particles per second a nozzle's opening passes: one layer each time the jet has moved one
  /// spacing (0 for fills and vents; a vent's exit speed follows its rate).
  double nozzleCapacity() const {
    return desc_.kind == EmitterKind::Nozzle ? double(layer_.size()) * desc_.speed / desc_.spacing : 0.0;
  }
  /// Lattice points of a nozzle's or vent's opening (one layer).
  std::size_t layerSize() const { return layer_.size(); }

  /// What a checkpoint must keep to continue emitting exactly.
  /// Written to checkpoints as raw bytes: the padding is spelled out and zeroed, so the same
  /// state gives the same checkpoint bytes (the layout is the one of checkpoint version 3).
  struct State {
    bool filled = false;
    std::uint8_t padding0[7] = {};
    double owed = 0.0;
    std::uint64_t emitted = 0;
    std::uint32_t layerCounter = 0;
    std::uint32_t padding1 = 0;
    double requested = 0.0;  ///< particles asked for (checkpoint version 3)
  };
  static_assert(sizeof(State) == 40, "checkpoint layout");
  State state() const {
    State s;
    s.filled = filled_;
    s.owed = owed_;
    s.emitted = emitted_;
    s.layerCounter = layerCounter_;
    s.requested = requested_;
    return s;
  }
  void restore(const State& s) {
    filled_ = s.filled;
    owed_ = s.owed;
    emitted_ = std::size_t(s.emitted);
    layerCounter_ = s.layerCounter;
    requested_ = s.requested;
  }

 private:
  std::size_t fill(ParticleSet<D>& particles, std::span<const Collider<D>> solids);
  /// One disc layer, `downstream` metres out along the jet from the nozzle centre.
  std::size_t emitLayer(ParticleSet<D>& particles, std::size_t wanted, double time, double downstream);
  std::vector<Vec<D>> candidateFill() const;
  /// A vent's inflow zone: what it emitted moves out at the exit velocity (its "inlet" attribute
  /// holds this vent's id; SPH treats such particles as moving walls) until it is kInletDepth
  /// spacings out of the opening, then joins the flow. So the vent extrudes at its rate whatever
  /// the lava in front resists, as SPH inlets prescribe the velocity of their buffer zone.
  void driveInlet(ParticleSet<D>& particles, double speed) const;
  static constexpr double kInletDepth = 2.0;

  EmitterDesc desc_;
  double mass_;
  bool filled_ = false;
  double owed_ = 0.0;                // particles due but not yet placed
  std::vector<Vec<D>> layer_;        // nozzle disc offsets (in world axes)
  float inletId_ = 1.0f;
  std::size_t emitted_ = 0;
  double requested_ = 0.0;           // particles asked for so far (fractional for rates)
  unsigned layerCounter_ = 0;
};

extern template class Emitter<2>;
extern template class Emitter<3>;

}  // namespace molten

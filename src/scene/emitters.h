#pragma once
// Emitters: lattice fills of a box, sphere or cylinder at t = 0, and nozzles/vents that emit disc layers of
// particles at a rate. No emitter places a particle into occupied space.
#include <vector>

#include "core/particles.h"
#include "scene/scene.h"

namespace molten {

template <int D>
class Emitter {
 public:
  Emitter(const EmitterDesc& desc, double density);

  /// Emits what is due in [time, time + dt). Returns the number of particles added.
  std::size_t emit(ParticleSet<D>& particles, double time, double dt);
  const EmitterDesc& desc() const { return desc_; }
  std::size_t emitted() const { return emitted_; }
  /// Particles per second this emitter asks for at a time (0 for fills; vents follow rate keys).
  double particleRate(double time = 0.0) const;

  /// What a checkpoint must keep to continue emitting exactly.
  struct State {
    bool filled = false;
    double owed = 0.0;
    std::uint64_t emitted = 0;
    std::uint32_t layerCounter = 0;
  };
  State state() const { return {filled_, owed_, emitted_, layerCounter_}; }
  void restore(const State& s) {
    filled_ = s.filled;
    owed_ = s.owed;
    emitted_ = std::size_t(s.emitted);
    layerCounter_ = s.layerCounter;
  }

 private:
  std::size_t fill(ParticleSet<D>& particles);
  /// One disc layer, `downstream` metres out along the jet from the nozzle centre.
  std::size_t emitLayer(ParticleSet<D>& particles, std::size_t wanted, double time, double downstream);
  std::vector<Vec<D>> candidateFill() const;

  EmitterDesc desc_;
  double mass_;
  bool filled_ = false;
  double owed_ = 0.0;                // particles due but not yet placed
  std::vector<Vec<D>> layer_;        // nozzle disc offsets (in world axes)
  std::size_t emitted_ = 0;
  unsigned layerCounter_ = 0;
};

extern template class Emitter<2>;
extern template class Emitter<3>;

}  // namespace molten

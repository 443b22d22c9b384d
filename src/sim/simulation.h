#pragma once
// A running scene: the particle set, colliders, emitters and the model, advanced frame by frame.
// A host can run several Simulations in one process (no globals).
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/collider.h"
#include "core/neighbor_grid.h"
#include "core/particles.h"
#include "material/thermal_stage.h"
#include "models/clavet.h"
#include "models/seed_field_host.h"
#include "models/sph.h"
#include "sim/emitters.h"
#include "scene/scene.h"

namespace molten {

class ByteWriter;

struct FrameReport {
  int frame = 0;              ///< the frame just completed (1-based)
  int steps = 0;
  std::size_t particles = 0;
  std::size_t emitted = 0, removed = 0;
  StepReport last;            ///< the last step's numerics
  double maxSpeed = 0.0;      ///< over the frame's steps, m/s
  double maxDensityError = 0.0;
  int neighborBuilds = 0;     ///< over the frame's steps
  double meanDensityError = 0.0;    ///< max over the frame's steps
  int pressureIterations = 0, viscosityIterations = 0, subSteps = 0;  ///< sums over the frame
  int divergenceIterations = 0;     ///< the part of pressureIterations spent in divergence solves
  double minDt = 0.0;               ///< smallest model sub-step, s (0: no step)
  double viscosityResidual = 0.0, densityResidual = 0.0;  ///< worst final solver residuals
  const char* failure = nullptr;    ///< why a solve diverged, if one did
  bool finite = true;
  /// Takes one step's report into the frame's sums and maxima.
  void add(const StepReport& step);
};
/// The frame's figures under the names the manifest and the Python module use.
nlohmann::json frameReportJson(const FrameReport& report);

/// What a volcanologist and an effects TD read per frame (manifest, progress line): how far the
/// flow reached, how much of it froze, what the emitters emitted against what they were asked.
struct FlowReport {
  double front = 0.0;            ///< m: farthest particle from the first emitter's anchor, across gravity
  double solidFraction = 0.0;    ///< share of particles in state 1 (0 without a thermal section)
  double meanTemperature = 0.0;  ///< K (0 without a thermal section)
  double emittedVolume = 0.0;    ///< m^3 (m^2 in 2D): all emitters, so far
  double requestedVolume = 0.0;  ///< m^3: the fills' lattice points and the vents' rate integrals, so far
  std::string shortfall;         ///< empty, or which emitters are behind what they were asked, by how much
};

template <int D>
class Simulation {
 public:
  explicit Simulation(const Scene& scene);
  /// The flow's figures now (after a frame).
  FlowReport flowReport() const;
  /// What the scene does that its author may not mean, one line each: fill points inside a solid
  /// collider (left out of the fill), with their count.
  std::vector<std::string> sceneWarnings() const;

  /// Advances one frame (scene.time.substeps fixed steps).
  FrameReport advanceFrame();
  /// One step of dt seconds: emit, model step, age, remove what left the domain.
  StepReport step(double dt);

  ParticleSet<D>& particles() { return particles_; }
  const ParticleSet<D>& particles() const { return particles_; }
  const Scene& scene() const { return scene_; }
  double time() const { return time_; }
  int frame() const { return frame_; }
  long steps() const { return steps_; }
  std::span<const Collider<D>> colliders() const { return colliders_; }
  /// The thermal stage's report of the last step (zeros without a "thermal" section).
  const ThermalReport& thermalReport() const { return thermalReport_; }

  /// Full state as bytes (particles, springs, emitters, colliders, clock): `--resume` continues
  /// from it exactly. Implemented in checkpoint.cpp. modelState false drops the model's solver
  /// state (SPH boundary particles and warm starts are rebuilt: the scene may have changed).
  std::string saveCheckpoint() const;
  /// The same bytes written to `file` as they are produced, holding no copy of the state in
  /// memory; not atomic: the caller writes to a temporary name and commits it.
  Status streamCheckpoint(const std::string& file, const std::string& name) const;
  Status loadCheckpoint(std::string_view bytes, const std::string& what, bool modelState = true);

 private:
  std::size_t removeOutsideDomain();
  void spatialSort();
  /// Prediction-relaxation (Clavet, and the seed field's host, which steps the same way) needs
  /// the step's start positions; SPH keeps none.
  bool modelUsesPreviousPositions() const { return !std::holds_alternative<SphModel<D>>(model_); }
  void checkFinite(StepReport& report);
  void writeCheckpoint(ByteWriter& w) const;  // all but the closing CRC

  Scene scene_;
  ParticleSet<D> particles_;
  std::vector<Collider<D>> colliders_;
  std::vector<Emitter<D>> emitters_;
  std::variant<ClavetModel<D>, SeedFieldHost<D>, SphModel<D>> model_;
  std::optional<ThermalStage<D>> thermal_;  // present when the scene has a "thermal" section
  ThermalReport thermalReport_;
  NeighborGrid<D> sortGrid_;
  Vec<D> gravity_{};
  double time_ = 0.0;
  int frame_ = 0;
  long steps_ = 0;
  std::size_t emittedThisFrame_ = 0, removedThisFrame_ = 0;
  std::string failure_;  // the text behind StepReport::failure of a non-finite step
};

extern template class Simulation<2>;
extern template class Simulation<3>;

}  // namespace molten

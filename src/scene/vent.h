#pragma once
// Vents: circular or elliptic openings on a surface that effuse lava at a volume rate given over
// time (m^3/s keyframes), with an exit speed (default rate / area, mass conservation across the
// opening) and an optional temperature. The rate and shape of a vent's EmitterDesc, read by the
// emitter (src/sim) and the particle budget; its keys are in scene/emitter_keys.h.
#include "scene/scene.h"

namespace molten {

/// Effusion rate at time t, m^3/s (m^2/s in 2D): linear between keys, held beyond them, zero
/// outside [start, stop).
double ventRate(const EmitterDesc& e, double t);
/// Opening area pi a b (3D) or width 2 a (2D).
double ventArea(const EmitterDesc& e, int dim);
/// Exit speed at time t, m/s.
double ventSpeed(const EmitterDesc& e, int dim, double t);
/// True when the in-plane offset (s along the first semi-axis, w along the second) is inside.
bool insideVentOutline(const EmitterDesc& e, double s, double w);

}  // namespace molten

#pragma once
// Particle attributes on surface-mesh vertices: a normalised SPH average (cubic spline kernel,
// Monaghan 1992) of the particles within the support h of each vertex, A(x) = sum_j W_j A_j /
// sum_j W_j, so every value is a convex combination of particle values and stays within their
// range; a vertex with no particle within h takes its nearest particle's values.
#include <array>
#include <span>
#include <vector>

#include "io/ply.h"

namespace molten {

/// One column per float particle column other than x, y, z (vx vy vz age temperature ...),
/// same names, one value per vertex. Deterministic at any thread count.
std::vector<PlyColumn> sampleParticleAttributes(const ParticleFrame& particles,
                                                std::span<const std::array<float, 3>> vertices, double support);

/// The particles' positions (columns x, y, z) as float triples.
std::vector<std::array<float, 3>> framePositions(const ParticleFrame& particles);

}  // namespace molten

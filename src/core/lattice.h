#pragma once
// Sums over a perfect particle lattice of spacing s: the reference state the models calibrate
// against (Clavet's rest density, SPH's kernel normalisation and Laplacian factor, the thermal
// conduction factor and surface exposure). One loop, so every calibration walks the same nodes.
#include <array>
#include <cmath>

#include "core/kernels.h"

namespace molten {

/// Lattice cells a support of radius h reaches from the origin, plus one.
inline int latticeReach(double h, double spacing) { return int(std::ceil(h / spacing)) + 1; }

/// Calls f(a, b, c) for every node (a, b, c) s of the lattice with |a|, |b|, |c| <= reach (c = 0 in
/// 2D), the origin included, in the order a, b, c.
template <int D, class F>
void forEachLatticeNode(int reach, F&& f) {
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b)
      for (int c = (D == 3 ? -reach : 0); c <= (D == 3 ? reach : 0); ++c) f(a, b, c);
}

/// The lattice node (a, b, c) s as a position.
template <int D>
Vec<D> latticeNode(int a, int b, int c, double spacing) {
  Vec<D> x;
  x[0] = a * spacing;
  x[1] = b * spacing;
  if constexpr (D == 3) x[2] = c * spacing;
  return x;
}

/// sum_j W(|x_j|) s^D over the lattice: 1 for an exact quadrature, the Shepard sum of a perfect
/// lattice otherwise. halfSpace: only the nodes at or below the origin's plane (last coordinate
/// <= 0), a flat free surface's neighbourhood.
template <int D>
double latticeKernelSum(const CubicSplineKernel<D>& W, double spacing, bool halfSpace = false) {
  double sum = 0.0;
  forEachLatticeNode<D>(latticeReach(W.h, spacing), [&](int a, int b, int c) {
    if (halfSpace && (D == 3 ? c : b) > 0) return;
    sum += W.W(spacing * std::sqrt(double(a * a + b * b + c * c)));
  });
  return sum * std::pow(spacing, D);
}

}  // namespace molten

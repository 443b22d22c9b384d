// The seed's Algorithm 1 read literally: every printed line does what it says wherever it is
// well-defined. Line numbers below count the printed pseudocode's lines from "for each particle i"
// as printed (27 lines with the two wrapped ones, line 1 "for each particle i", line 27
// "i.outForce += gravity*0.1"); docs/seed_field.md has the numbered listing.
// Interpretation choices, each where the print is not well-defined:
//   - ijN of coincident particles: a zero vector stays zero (no direction, no impulse).
//   - lines 10–11, one ')' too many: the last one is dropped, so beta*u*u stays outside dT*(1.0 - d).
//   - lines 12–13, `vI/2.0*S`: C precedence, (vI / 2) * S.
//   - lines 23–27 stand after both "end for" with i out of scope; they are read as the per-particle
//     epilogue of i's loop. Since later i never touch an earlier particle (they visit j > i only),
//     running them after all pairs, as here, gives the same result.
//   - lines 24–25: the unbalanced '(' closes at the end of the statement: F += -((age / MAXFRAMES) * F).
//   - i.age is compared with 50 and divided by MAXFRAMES: frames (host ages in s times fps).
//   - "j > i" is the order of the particle ids when the host gives them (Maya's particle ids),
//     else the array order.
#include <cstdint>
#include <span>

#include "models/seed_field.h"

namespace molten {
namespace {

constexpr double kSeedForceDivisor = 5.0;  // line 26: i.outForce /= S*5

/// Lines 7–15 for one pair: the "impulse" of a separating pair (u > 0 with ij = i - j), with the
/// weight (1 - d) that is negative wherever line 7's test lets it act (d > 2r).
template <int D>
bool literalImpulse(std::uint32_t i, std::uint32_t j, const Vec<D>& ijN, double d, const FieldParticles<D>& p,
                    const SeedFieldSettings& s, double dt, std::span<Vec<D>> forces) {
  const double u = dot(p.velocities[i] - p.velocities[j], ijN);  // line 8
  if (!(u > 0.0)) return false;                                   // line 9
  const Vec<D> vI = ijN * (dt * (1.0 - d) * (s.viscosity * u) + s.beta * u * u);  // lines 10–11
  forces[i] -= vI / 2.0 * s.impulseScale;                         // line 12
  forces[j] += vI / 2.0 * s.impulseScale;                         // line 13
  return true;
}

}  // namespace

template <int D>
std::size_t literalPairs(const FieldParticles<D>& p, std::span<const double> ageFrames,
                         const SeedFieldSettings& s, double dt, std::span<const std::uint32_t> order,
                         std::span<Vec<D>> forces, std::span<Vec<D>> centre) {
  const std::size_t n = p.size();
  const double r = s.radius;
  const double R = s.cohesionRadiusRatio * r;  // line 16: R = 2.5*r
  std::size_t active = 0;
  for (std::size_t a = 0; a < n; ++a) {        // line 1: for each particle i
    const std::uint32_t i = order[a];
    Vec<D> com{};                              // line 2: reset com (the counter is never read)
    for (std::size_t b = a + 1; b < n; ++b) {  // line 3: for each particle j > i
      const std::uint32_t j = order[b];
      const Vec<D> ij = p.positions[i] - p.positions[j];     // line 4: from j to i
      const double length = norm(ij);
      const Vec<D> ijN = length > 0.0 ? ij / length : Vec<D>{};  // line 5
      const double d = length * r;                           // line 6: length times radius
      if (d > 2.0 * r)                                       // line 7: acts on far pairs only
        active += literalImpulse(i, j, ijN, d, p, s, dt, forces);
      if (d < R && ageFrames[i] > s.ageThreshold) com += p.positions[j];  // lines 17–19: absolute
    }
    centre[i] = com;
  }
  return active;
}

template <int D>
void literalFinish(std::span<const double> ageFrames, const SeedFieldSettings& s, double maxFrames,
                   const Vec<D>& gravity, std::span<const Vec<D>> centre, std::span<Vec<D>> forces) {
  for (std::size_t i = 0; i < forces.size(); ++i) {
    Vec<D> f = forces[i];
    f += centre[i] * s.cohesion;                   // line 23: i.outForce += center*0.5
    f += -1.0 * ((ageFrames[i] / maxFrames) * f);  // lines 24–25: fades every force with age
    f = f / (s.impulseScale * kSeedForceDivisor);  // line 26: i.outForce /= S*5
    f += gravity * s.gravityScale;                 // line 27: i.outForce += gravity*0.1
    forces[i] = f;
  }
}

#define MOLTEN_INSTANTIATE_SEED_LITERAL(D)                                                              \
  template std::size_t literalPairs<D>(const FieldParticles<D>&, std::span<const double>,               \
                                       const SeedFieldSettings&, double, std::span<const std::uint32_t>, \
                                       std::span<Vec<D>>, std::span<Vec<D>>);                           \
  template void literalFinish<D>(std::span<const double>, const SeedFieldSettings&, double, const Vec<D>&, \
                                 std::span<const Vec<D>>, std::span<Vec<D>>);

MOLTEN_INSTANTIATE_SEED_LITERAL(2)
MOLTEN_INSTANTIATE_SEED_LITERAL(3)

}  // namespace molten

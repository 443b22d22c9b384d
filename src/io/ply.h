#pragma once
// Particle cache frames as binary little-endian PLY (one "vertex" element, one property per
// column), readable by Blender, ParaView and Houdini. Columns: x y z vx vy vz age id, then any
// model attribute (temperature, viscosity, ...). 2D scenes write z = vz = 0.
#include <cstdint>
#include <string>
#include <vector>

#include "core/particles.h"
#include "core/result.h"

namespace molten {

struct PlyColumn {
  std::string name;
  bool integer = false;           ///< uint32 ("uint") if true, else float32 ("float")
  std::vector<float> values;      ///< float columns
  std::vector<std::uint32_t> ids; ///< integer columns
};

struct ParticleFrame {
  std::size_t count = 0;
  std::vector<PlyColumn> columns;
  std::vector<std::string> comments;  ///< header comments ("comment key value")

  const PlyColumn* column(const std::string& name) const;
};

template <int D>
ParticleFrame frameFromParticles(const ParticleSet<D>& particles);

/// Binary little-endian PLY, written atomically.
Status writePly(const std::string& path, const ParticleFrame& frame);
/// Reads binary little-endian PLY with float, double, uchar, int and uint properties.
Result<ParticleFrame> readPly(const std::string& path);

}  // namespace molten

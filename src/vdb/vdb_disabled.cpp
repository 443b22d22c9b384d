// Stand-ins for a build without OpenVDB (-DMOLTEN_WITH_OPENVDB=OFF): every VDB feature reports,
// in one line, that it is missing and how to get it.
#include <fmt/format.h>

#include "vdb/vdb.h"

namespace molten {

bool vdbAvailable() { return false; }

std::string vdbUnavailableMessage(std::string_view feature) {
  return fmt::format("{} needs OpenVDB, but this molten was built with -DMOLTEN_WITH_OPENVDB=OFF "
                     "(install libopenvdb-dev libboost-iostreams-dev zlib1g-dev and rebuild with the option ON)",
                     feature);
}

Result<SurfaceTriangles> meshParticleSurface(std::span<const std::array<float, 3>>, const LevelSetParams&,
                                         const std::string&) {
  return Error{vdbUnavailableMessage("surface meshing")};
}

Status writeVdbPoints(const std::string& path, const ParticleFrame&) {
  return Error{fmt::format("{}: {}", path, vdbUnavailableMessage("the VDB point cache (output.format \"vdb\")"))};
}

Result<ParticleFrame> readVdbPoints(const std::string& path) {
  return Error{fmt::format("{}: {}", path, vdbUnavailableMessage("reading VDB point caches"))};
}

}  // namespace molten

#pragma once
// PLY triangle meshes (ascii 1.0 and binary_little_endian 1.0), for mesh_loader.
#include <string>

#include "core/result.h"
#include "core/sdf_grid.h"

namespace molten {

/// Reads the "vertex" (x, y, z) and "face" (vertex_indices or vertex_index list) elements; other
/// elements and properties are skipped. Polygons are fanned into triangles. Not validated.
Result<TriangleMesh> readPlyMesh(const std::string& file);

}  // namespace molten

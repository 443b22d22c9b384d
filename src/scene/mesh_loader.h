#pragma once
// Triangle meshes from OBJ (v / f records; polygons are fanned into triangles) and PLY (ascii and
// binary_little_endian; a "vertex" element with x, y, z and a "face" element with a vertex index
// list). Errors are one line naming the file and, for text formats, the line.
#include <string>

#include "core/result.h"
#include "core/sdf_grid.h"

namespace molten {

/// Loads by extension (.obj, .ply) and checks the mesh is usable as a solid (validateMesh).
Result<TriangleMesh> loadMesh(const std::string& file);
Result<TriangleMesh> loadObj(const std::string& file);
Result<TriangleMesh> loadPly(const std::string& file);

/// Degenerate meshes are errors: no triangles, indices out of range, non-finite coordinates, every
/// triangle of zero area, or a bounding box with no thickness. Zero-area triangles are dropped.
Status validateMesh(TriangleMesh& mesh, const std::string& file);

}  // namespace molten

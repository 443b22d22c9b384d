#pragma once
// Surface previews (`molten render --surface`): each frame meshed as `molten mesh` meshes it
// (OpenVDB level set, attributes sampled onto the vertices) and drawn by the preview renderer as
// a shaded surface, coloured by the same attribute, colour map and film-wide range as the
// particle previews. Needs OpenVDB: without it every call returns an Error that says so.
#include "core/result.h"
#include "io/mesh_ply.h"
#include "io/ply.h"
#include "render/image.h"
#include "render/preview.h"

namespace molten {

/// Voxel edge of a preview's level set, in particle spacings (molten mesh's default is 2/3).
inline constexpr double kPreviewVoxelPerSpacing = 1.0;

/// The surface of `frame` (3D), meshed as molten mesh does for context.particleSpacing with its
/// default radius and smoothing, at kPreviewVoxelPerSpacing voxels.
Result<SurfaceMesh> meshPreviewSurface(const ParticleFrame& frame, const PreviewContext& context);

/// Draws a mesh made by meshPreviewSurface (or meshFrame) from `frame`: the framing and, without
/// a film range, the colour range come from the particles, so sprites and surface match.
Result<Image> renderSurfacePreview(const ParticleFrame& frame, const SurfaceMesh& mesh,
                                   const PreviewSettings& settings, const PreviewContext& context);

/// Both, one frame start to finish.
Result<Image> renderSurfacePreview(const ParticleFrame& frame, const PreviewSettings& settings,
                                   const PreviewContext& context);

}  // namespace molten

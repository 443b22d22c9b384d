#include "pipeline/surface_preview.h"

#include <fmt/format.h>

#include "core/parallel.h"
#include "pipeline/mesh_cache.h"
#include "vdb/vdb.h"

namespace molten {
namespace {

/// The mesh's vertices as a frame (x y z and the sampled columns), so the attribute ("speed"
/// included) is read exactly as it is read from particles.
ParticleFrame vertexFrame(const SurfaceMesh& mesh) {
  ParticleFrame f;
  f.count = mesh.geometry.vertices.size();
  for (int k = 0; k < 3; ++k) {
    PlyColumn c{std::string(1, char('x' + k)), false, {}, {}};
    c.values.reserve(f.count);
    for (const auto& v : mesh.geometry.vertices) c.values.push_back(v[std::size_t(k)]);
    f.columns.push_back(std::move(c));
  }
  for (const PlyColumn& c : mesh.vertexAttributes) f.columns.push_back(c);
  return f;
}

}  // namespace

Result<SurfaceMesh> meshPreviewSurface(const ParticleFrame& frame, const PreviewContext& context) {
  if (context.dimension != 3)
    return Error{fmt::format("--surface needs a 3D cache (this one is {}D)", context.dimension)};
  if (!vdbAvailable()) return Error{vdbUnavailableMessage("molten render --surface")};
  // One voxel per spacing, not molten mesh's 2/3: (3/2)^3 = 3.4 times fewer voxels to rasterise
  // and filter, which is most of a frame's time, and the default radius (1.5 spacings) is still
  // the 1.5 voxels the level set needs. Finer detail than a spacing is below a preview's pixels.
  return meshFrame(frame, SurfaceSettings{.spacing = context.particleSpacing,
                                          .voxel = kPreviewVoxelPerSpacing * context.particleSpacing});
}

Result<Image> renderSurfacePreview(const ParticleFrame& frame, const SurfaceMesh& mesh,
                                   const PreviewSettings& settings, const PreviewContext& context) {
  auto particleValues = attributeValues(frame, settings.attribute);
  if (!particleValues) return particleValues.error();
  const ParticleFrame vertices = vertexFrame(mesh);
  auto values = attributeValues(vertices, settings.attribute);
  if (!values) return Error{fmt::format("surface vertices: {}", values.error().message)};
  Bounds framing;
  if (context.framing) framing = *context.framing;
  else if (auto b = frameBounds(frame)) framing = b.value();
  else return b.error();
  const ColorMap map(settings.attribute, colourRange(settings, context.range, particleValues.value()),
                     context.solidus);
  std::vector<Rgb> colours(vertices.count);
  parallelFor(0, vertices.count, [&](std::size_t i) { colours[i] = map(values.value()[i]); }, 4096);
  // Framed as the sprites are, so a film switched between the two keeps its camera.
  const double radius = settings.radius > 0.0 ? settings.radius : 0.5 * context.particleSpacing;
  RenderView view = makeView(settings, framing, context.dimension, radius, context.world);
  view.backdrop = context.backdrop;
  return renderSurface({mesh.geometry.vertices, mesh.geometry.triangles, colours}, view);
}

Result<Image> renderSurfacePreview(const ParticleFrame& frame, const PreviewSettings& settings,
                                   const PreviewContext& context) {
  auto mesh = meshPreviewSurface(frame, context);
  if (!mesh) return mesh.error();
  return renderSurfacePreview(frame, mesh.value(), settings, context);
}

}  // namespace molten

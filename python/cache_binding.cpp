// molten.read_cache_frame and molten.mesh_cache: the cache readers of `molten info/render/mesh`
// for hosts that play caches back (the Blender add-on): PLY or VDB-points frames by extension, and
// the surface meshes of `molten mesh`. VDB needs a build with MOLTEN_WITH_OPENVDB; without it both
// raise molten.Error saying so.
#include <optional>

#include <pybind11/stl.h>

#include "bindings.h"
#include "pipeline/cache_frames.h"
#include "pipeline/mesh_cache.h"
#include "vdb/vdb.h"

namespace molten::python {
namespace {

py::dict columnsDict(ParticleFrame& frame) {
  py::dict d;
  for (PlyColumn& c : frame.columns) {
    if (c.integer) d[py::str(c.name)] = py::array_t<std::uint32_t>(py::ssize_t(c.ids.size()), c.ids.data());
    else d[py::str(c.name)] = py::array_t<float>(py::ssize_t(c.values.size()), c.values.data());
  }
  return d;
}

py::dict readCacheFramePy(const std::string& path) {
  std::optional<Result<ParticleFrame>> frame;
  {
    py::gil_scoped_release release;  // a VDB frame of 100k points takes a while to decode
    frame.emplace(readCacheFrame(path));
  }
  ParticleFrame f = unwrap(std::move(*frame));
  return columnsDict(f);
}

py::dict meshCachePy(const std::string& cache, std::optional<std::string> outputDir, std::optional<double> radius,
                     std::optional<double> voxel, std::optional<std::string> frames, int threads) {
  if (threads < 0) throw MoltenError("mesh_cache: threads must be >= 0");
  MeshOptions o;
  o.cache = cache;
  o.outputDirectory = std::move(outputDir);
  o.radius = radius;
  o.voxel = voxel;
  o.frames = std::move(frames);
  o.threads = threads;
  std::optional<Result<MeshSummary>> result;
  {
    py::gil_scoped_release release;
    result.emplace(meshCache(o));
  }
  const MeshSummary s = unwrap(std::move(*result));
  return py::dict(py::arg("directory") = s.directory, py::arg("first_frame") = s.firstFrame,
                  py::arg("last_frame") = s.lastFrame, py::arg("vertices") = s.vertices,
                  py::arg("triangles") = s.triangles, py::arg("seconds_per_frame") = s.secondsPerFrame);
}

}  // namespace

void bindCache(py::module_& m) {
  m.def("read_cache_frame", &readCacheFramePy, py::arg("path"),
        "Reads a cache frame of either format, chosen by extension: frame_NNNN.vdb (VDB points) or PLY.\n"
        "Returns the dict of numpy arrays read_frame returns (x y z vx vy vz age, id, attributes).");
  m.def("mesh_cache", &meshCachePy, py::arg("cache"), py::arg("output_dir") = py::none(),
        py::arg("radius") = py::none(), py::arg("voxel") = py::none(), py::arg("frames") = py::none(),
        py::arg("threads") = 0,
        "Surface meshes of a 3D cache like `molten mesh` (docs/meshing.md): CACHE/mesh/surface_NNNN.ply\n"
        "by default. frames 'A:B', 'A:', ':B' or 'A'. Returns dict(directory, first_frame, last_frame,\n"
        "vertices, triangles (of the last frame), seconds_per_frame).");
  m.def("vdb_available", &vdbAvailable, "True when this build reads and writes OpenVDB (meshing, VDB caches).");
}

}  // namespace molten::python

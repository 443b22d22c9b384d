// VDB point caches (OpenVDB PointDataGrid) for Houdini users. The other of the two translation
// units that include OpenVDB (see vdb.h).
#include <algorithm>
#include <numeric>

#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/io/File.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointCount.h>

#include "io/atomic_file.h"
#include "vdb/vdb_plugin.h"

namespace molten {
namespace {
namespace vp = openvdb::points;
using Vec3Array = std::vector<openvdb::Vec3f>;

constexpr const char* kGridName = "points";
constexpr const char* kColumnsKey = "molten_columns";  // column order, "x,y,z,vx,..." (kept on read)

bool isVectorColumn(const std::string& name) {
  return name == "x" || name == "y" || name == "z" || name == "vx" || name == "vy" || name == "vz";
}

Vec3Array gatherVec3(const ParticleFrame& f, const char* a, const char* b, const char* c) {
  Vec3Array out(f.count, openvdb::Vec3f(0.0f));
  const PlyColumn* col[3] = {f.column(a), f.column(b), f.column(c)};
  for (int k = 0; k < 3; ++k)
    if (col[k])
      for (std::size_t i = 0; i < f.count; ++i) out[i][k] = col[k]->values[i];
  return out;
}

template <class T>
void addAttribute(vp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const std::string& name,
                  const std::vector<T>& values) {
  vp::appendAttribute<T>(grid.tree(), name);
  vp::populateAttribute(grid.tree(), index.tree(), name, vp::PointAttributeVector<T>(values));
}

vp::PointDataGrid::Ptr buildGrid(const ParticleFrame& f) {
  const Vec3Array P = gatherVec3(f, "x", "y", "z");
  const vp::PointAttributeVector<openvdb::Vec3f> wrapped(P);
  const float voxel = f.count > 0 ? vp::computeVoxelSize(wrapped, 8) : 1.0f;
  const auto transform = openvdb::math::Transform::createLinearTransform(voxel);
  auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(wrapped, *transform);
  auto grid = vp::createPointDataGrid<vp::NullCodec, vp::PointDataGrid>(*index, wrapped, *transform);
  if (f.column("vx")) addAttribute(*grid, *index, "v", gatherVec3(f, "vx", "vy", "vz"));
  for (const PlyColumn& c : f.columns) {
    if (isVectorColumn(c.name)) continue;
    if (!c.integer) addAttribute(*grid, *index, c.name, c.values);
    else {  // uint32 ids as int32, bit for bit (VDB has no unsigned attribute type)
      std::vector<std::int32_t> v(c.ids.size());
      std::transform(c.ids.begin(), c.ids.end(), v.begin(), [](std::uint32_t u) { return std::int32_t(u); });
      addAttribute(*grid, *index, c.name, v);
    }
  }
  std::string order;
  for (const PlyColumn& c : f.columns) order += (order.empty() ? "" : ",") + c.name;
  grid->insertMeta(kColumnsKey, openvdb::StringMetadata(order));
  for (std::size_t k = 0; k < f.comments.size(); ++k)
    grid->insertMeta(fmt::format("molten_comment_{}", k), openvdb::StringMetadata(f.comments[k]));
  grid->setName(kGridName);
  return grid;
}

}  // namespace

Status vdb_plugin::writeVdbPoints(const std::string& path, const ParticleFrame& frame) {
  if (!frame.column("x") || !frame.column("y") || !frame.column("z"))
    return Error{fmt::format("{}: a frame needs x, y and z columns", path)};
  openvdb::initialize();
  const std::string tmp = temporaryPath(path);
  try {
    openvdb::io::File file(tmp);
    file.write(openvdb::GridPtrVec{buildGrid(frame)});
    file.close();
  } catch (const std::exception& e) {
    return Error{fmt::format("{}: cannot write VDB points ({})", path, e.what())};
  }
  return commitTemporary(tmp, path);
}

namespace {

/// Values of every supported attribute, gathered leaf by leaf in the grid's point order.
struct Gathered {
  std::vector<std::string> names;               // attribute names, descriptor order
  std::vector<std::vector<float>> floats;       // per attribute: scalars, or 3 per point for vectors
  std::vector<std::vector<std::int32_t>> ints;
  std::vector<int> kind;                        // 0 float, 1 int32, 2 vec3 (P in world space)
};

Status describe(const vp::PointDataTree::LeafNodeType& leaf, Gathered& g, const std::string& path) {
  const auto& desc = leaf.attributeSet().descriptor();
  for (const auto& [name, pos] : desc.map()) {
    const openvdb::points::AttributeArray& a = leaf.constAttributeArray(pos);
    if (vp::isGroup(a)) continue;
    const int kind = a.hasValueType<float>() ? 0 : a.hasValueType<std::int32_t>() ? 1
                   : a.hasValueType<openvdb::Vec3f>() ? 2 : -1;
    if (kind < 0) return Error{fmt::format("{}: point attribute {} has unsupported type {}", path, name, a.type().first)};
    g.names.push_back(name);
    g.kind.push_back(kind);
  }
  g.floats.resize(g.names.size());
  g.ints.resize(g.names.size());
  return okStatus();
}

void gatherLeaf(const vp::PointDataTree::LeafNodeType& leaf, const openvdb::math::Transform& xf, Gathered& g) {
  for (std::size_t k = 0; k < g.names.size(); ++k) {
    const auto& a = leaf.constAttributeArray(g.names[k]);
    if (g.kind[k] == 0) {
      vp::AttributeHandle<float> h(a);
      for (auto i = leaf.beginIndexOn(); i; ++i) g.floats[k].push_back(h.get(*i));
    } else if (g.kind[k] == 1) {
      vp::AttributeHandle<std::int32_t> h(a);
      for (auto i = leaf.beginIndexOn(); i; ++i) g.ints[k].push_back(h.get(*i));
    } else {
      vp::AttributeHandle<openvdb::Vec3f> h(a);
      const bool world = g.names[k] == "P";  // P is stored relative to its voxel centre
      for (auto i = leaf.beginIndexOn(); i; ++i) {
        openvdb::Vec3d v = h.get(*i);
        if (world) v = xf.indexToWorld(v + i.getCoord().asVec3d());
        for (int c = 0; c < 3; ++c) g.floats[k].push_back(float(v[c]));
      }
    }
  }
}

std::vector<PlyColumn> toColumns(const Gathered& g) {
  std::vector<PlyColumn> out;
  for (std::size_t k = 0; k < g.names.size(); ++k) {
    const std::string& n = g.names[k];
    if (g.kind[k] == 0) out.push_back({n, false, g.floats[k], {}});
    if (g.kind[k] == 1) out.push_back({n, true, {}, {g.ints[k].begin(), g.ints[k].end()}});
    if (g.kind[k] != 2) continue;
    const bool pos = n == "P", vel = n == "v";
    for (int c = 0; c < 3; ++c) {
      PlyColumn col{pos ? std::string(1, "xyz"[c]) : vel ? fmt::format("v{}", "xyz"[c]) : fmt::format("{}_{}", n, "xyz"[c]),
                    false, std::vector<float>(g.floats[k].size() / 3), {}};
      for (std::size_t i = 0; i < col.values.size(); ++i) col.values[i] = g.floats[k][3 * i + c];
      out.push_back(std::move(col));
    }
  }
  return out;
}

/// Restores the writer's column order and sorts the points by id (VDB stores them by voxel).
void canonicalise(ParticleFrame& f, const std::string& order) {
  std::vector<PlyColumn> sorted;
  std::size_t start = 0;
  while (!order.empty() && start <= order.size()) {
    const std::size_t comma = std::min(order.find(',', start), order.size());
    const std::string name = order.substr(start, comma - start);
    for (PlyColumn& c : f.columns)
      if (c.name == name && !name.empty()) sorted.push_back(std::move(c)), c.name.clear();
    start = comma + 1;
  }
  for (PlyColumn& c : f.columns)
    if (!c.name.empty()) sorted.push_back(std::move(c));
  f.columns = std::move(sorted);
  const PlyColumn* id = f.column("id");
  if (!id || !id->integer) return;
  std::vector<std::uint32_t> perm(f.count);
  std::iota(perm.begin(), perm.end(), 0u);
  std::stable_sort(perm.begin(), perm.end(), [&](std::uint32_t a, std::uint32_t b) { return id->ids[a] < id->ids[b]; });
  for (PlyColumn& c : f.columns) {
    if (c.integer) { auto v = c.ids; for (std::size_t i = 0; i < f.count; ++i) c.ids[i] = v[perm[i]]; }
    else { auto v = c.values; for (std::size_t i = 0; i < f.count; ++i) c.values[i] = v[perm[i]]; }
  }
}

Result<vp::PointDataGrid::Ptr> openPointGrid(const std::string& path) {
  openvdb::GridPtrVecPtr grids;
  try {
    openvdb::io::File file(path);
    file.open();
    grids = file.getGrids();
    file.close();
  } catch (const std::exception& e) {
    return Error{fmt::format("{}: cannot read VDB ({})", path, e.what())};
  }
  for (const auto& base : *grids)
    if (auto grid = openvdb::gridPtrCast<vp::PointDataGrid>(base)) return grid;
  return Error{fmt::format("{}: no point data grid in the file", path)};
}

}  // namespace

Result<ParticleFrame> vdb_plugin::readVdbPoints(const std::string& path) {
  openvdb::initialize();
  auto grid = openPointGrid(path);
  if (!grid) return grid.error();
  const vp::PointDataGrid& g = *grid.value();
  Gathered gathered;
  ParticleFrame frame;
  frame.count = std::size_t(vp::pointCount(g.tree()));
  if (auto leaf = g.tree().cbeginLeaf()) {
    if (Status s = describe(*leaf, gathered, path); !s) return s.error();
    for (; leaf; ++leaf) gatherLeaf(*leaf, g.transform(), gathered);
  }
  frame.columns = toColumns(gathered);
  const auto order = g.getMetadata<openvdb::StringMetadata>(kColumnsKey);
  if (frame.count == 0 && order)  // an empty grid keeps no attributes: restore the names alone
    for (std::size_t start = 0; start <= order->value().size();) {
      const std::string& text = order->value();
      const std::size_t comma = std::min(text.find(',', start), text.size());
      const std::string name = text.substr(start, comma - start);
      frame.columns.push_back({name, name == "id", {}, {}});
      start = comma + 1;
    }
  for (int k = 0; auto meta = g.getMetadata<openvdb::StringMetadata>(fmt::format("molten_comment_{}", k)); ++k)
    frame.comments.push_back(meta->value());
  canonicalise(frame, order ? order->value() : std::string());
  return frame;
}

}  // namespace molten

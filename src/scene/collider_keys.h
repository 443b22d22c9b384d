#pragma once
// The keys of a "colliders" entry, declared once per collider type (FieldSpec tables): the parser,
// `molten keys` and docs/scene_format.md read them. Sampled shapes, motion and heat sinks:
// docs/colliders.md.
#include <string>
#include <vector>

#include "io/strict_json.h"
#include "scene/scene.h"

namespace molten {

/// Largest signed distance grid a mesh collider may ask for (nodes).
inline constexpr long kMaxSdfNodes = 8'000'000;

/// The file of a "mesh" collider and how it is placed and sampled.
struct MeshColliderFile {
  std::string file;
  double scale = 1.0;
  VectorValue offset{};
  double voxelSize = 0.0;  ///< omitted: 1/48 of the mesh's largest extent
  double padding = 0.0;    ///< omitted: 3 voxels
  bool inside = false;
};

/// The file of a "heightfield" collider and where it lies.
struct HeightfieldFile {
  std::string file;
  std::optional<double> cellSize, verticalScale;
  VectorValue origin{};
};

/// Keys every collider takes (type, name, friction, ...).
const std::vector<FieldSpec<ColliderDesc>>& colliderKeys();
/// The keys of an analytic collider shape (plane, box, sphere, capsule).
std::vector<FieldSpec<ColliderDesc>> colliderShapeKeys(ColliderShape shape);
const std::vector<FieldSpec<MeshColliderFile>>& meshColliderKeys();
const std::vector<FieldSpec<HeightfieldFile>>& heightfieldKeys();
/// Keyframed motion (any shape): "pivot" and "keys".
const std::vector<FieldSpec<ColliderDesc>>& colliderMotionKeys();

/// Reads colliders[index] and loads its data file, if any (a path relative to the scene file's
/// directory). Errors name the scene file and key, and the data file.
ColliderDesc parseCollider(const ObjectReader& r, int dim, std::size_t index, bool thermal);
/// A data file's path as given in the scene file: relative paths start at the scene's directory.
std::string sceneRelativePath(const std::string& sceneFile, const std::string& path);

/// The "colliders" part of the key reference (markdown).
std::string colliderKeyReference();

}  // namespace molten

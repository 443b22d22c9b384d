// vdb.h over the plug-in libmolten_vdb.so (vdb_plugin.h), opened with dlopen on the first VDB call.
// It is looked for at $MOLTEN_VDB_PLUGIN alone where that is set; else next to the binary or
// module that holds this code and next to the running executable, one directory above each
// (tests/ and python/ of a build tree), and in the build tree it came from.
#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

#include <fmt/format.h>

#include "vdb/vdb_plugin.h"

namespace molten {
namespace {

struct Plugin {
  const VdbPluginApi* api = nullptr;
  std::string problem;  ///< why there is no api
};

std::vector<std::string> candidates() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("MOLTEN_VDB_PLUGIN"); env && *env) return {env};
  // The binary or module that holds this code: dladdr names a shared object by its path, but the
  // main program by its argv[0] (no directory when found on PATH), so /proc/self/exe as well.
  std::vector<std::filesystem::path> images;
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&candidates), &info) && info.dli_fname && info.dli_fname[0] == '/')
    images.emplace_back(info.dli_fname);
  std::error_code ec;
  if (auto exe = std::filesystem::read_symlink("/proc/self/exe", ec); !ec) images.push_back(exe);
  for (const std::filesystem::path& image : images) {
    const std::filesystem::path self = std::filesystem::weakly_canonical(image, ec);
    if (ec) continue;
    paths.push_back((self.parent_path() / "libmolten_vdb.so").string());
    paths.push_back((self.parent_path().parent_path() / "libmolten_vdb.so").string());
  }
#ifdef MOLTEN_VDB_PLUGIN_BUILD_PATH
  paths.emplace_back(MOLTEN_VDB_PLUGIN_BUILD_PATH);
#endif
  std::vector<std::string> unique;
  for (const std::string& p : paths)
    if (std::find(unique.begin(), unique.end(), p) == unique.end()) unique.push_back(p);
  return unique;
}

Plugin open() {
  Plugin plugin;
  std::string tried;
  auto refused = [&](const std::string& path, const std::string& why) {
    tried += fmt::format("{}{} ({})", tried.empty() ? "" : ", ", path, why);
  };
  for (const std::string& path : candidates()) {
    if (!std::filesystem::exists(path)) {
      refused(path, "missing");
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      refused(path, dlerror());
      continue;
    }
    using Entry = const VdbPluginApi* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, kVdbPluginEntry));
    const VdbPluginApi* api = entry ? entry() : nullptr;
    if (!api || api->version != kVdbPluginVersion) {
      refused(path, fmt::format("not a molten VDB plug-in of version {}", kVdbPluginVersion));
      dlclose(handle);
      continue;
    }
    plugin.api = api;  // kept open for the life of the process
    return plugin;
  }
  plugin.problem = fmt::format("the OpenVDB plug-in libmolten_vdb.so could not be loaded (tried: {}); "
                               "set MOLTEN_VDB_PLUGIN to its path", tried);
  return plugin;
}

const Plugin& plugin() {
  static std::once_flag once;
  static Plugin p;
  std::call_once(once, [] { p = open(); });
  return p;
}

}  // namespace

bool vdbAvailable() { return plugin().api != nullptr; }

std::string vdbUnavailableMessage(std::string_view feature) {
  const Plugin& p = plugin();
  return p.api ? fmt::format("{} is available", feature) : fmt::format("{} needs OpenVDB: {}", feature, p.problem);
}

Result<SurfaceTriangles> meshParticleSurface(std::span<const std::array<float, 3>> centres,
                                             const LevelSetParams& params, const std::string& levelSetPath) {
  if (const VdbPluginApi* api = plugin().api) return api->meshParticleSurface(centres, params, levelSetPath);
  return Error{vdbUnavailableMessage("surface meshing")};
}

Status writeVdbPoints(const std::string& path, const ParticleFrame& frame) {
  if (const VdbPluginApi* api = plugin().api) return api->writeVdbPoints(path, frame);
  return Error{fmt::format("{}: {}", path, vdbUnavailableMessage("the VDB point cache (output.format \"vdb\")"))};
}

Result<ParticleFrame> readVdbPoints(const std::string& path) {
  if (const VdbPluginApi* api = plugin().api) return api->readVdbPoints(path);
  return Error{fmt::format("{}: {}", path, vdbUnavailableMessage("reading VDB point caches"))};
}

}  // namespace molten

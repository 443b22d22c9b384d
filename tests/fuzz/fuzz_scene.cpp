// Fuzz target: bytes as a scene file, through loadScene, the entry point of `molten validate`.
// The bytes live in an anonymous in-memory file (memfd) so that readJsonFile's own path (file
// read, syntax-error line numbers) is exercised too, with no disk traffic per input. Files a scene
// refers to (meshes, height maps) resolve next to that file, i.e. nowhere: their loaders are not
// this target's subject, only the scene keys that name them.
#include "fuzz_scene.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>

#include "scene/scene.h"

namespace molten::fuzz {
namespace {

struct MemoryFile {
  int fd = -1;
  std::string path;
  MemoryFile() {
    fd = memfd_create("molten_fuzz_scene", 0);
    if (fd < 0) {
      std::perror("fuzz_scene: memfd_create");
      std::abort();
    }
    path = "/proc/self/fd/" + std::to_string(fd);
  }
  void write(const std::uint8_t* data, std::size_t size) const {
    if (ftruncate(fd, 0) != 0) std::abort();
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = pwrite(fd, data + done, size - done, off_t(done));
      if (n <= 0) std::abort();
      done += std::size_t(n);
    }
  }
};

[[noreturn]] void broken(const std::string& what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_scene: contract broken: %s: %s\n", what.c_str(), detail.c_str());
  std::abort();
}

// The bad-input contract of README.md: a message that names the file. (That it is one line is
// counted by the driver, not enforced here: values are echoed verbatim, see docs/reliability.md.)
void checkError(const std::string& file, const std::string& message) {
  if (message.empty()) broken("empty error message", "");
  if (message.rfind(file, 0) != 0) broken("error message does not start with the file name", message);
}

// What every accepted scene guarantees to the simulation (scene/scene.h).
void checkScene(const Scene& s) {
  if (s.dimension != 2 && s.dimension != 3) broken("dimension", std::to_string(s.dimension));
  if (!(s.particleSpacing > 0.0) || !std::isfinite(s.particleSpacing))
    broken("particle_spacing", std::to_string(s.particleSpacing));
  if (s.time.frames < 1 || s.time.substeps < 1 || !(s.time.fps > 0.0) || !std::isfinite(s.time.fps))
    broken("time", std::to_string(s.time.frames) + " frames");
  if (s.emitters.empty()) broken("emitters", "none");
  for (const EmitterDesc& e : s.emitters)
    if (!(e.spacing > 0.0) || !std::isfinite(e.spacing)) broken("emitter spacing", e.name);
  if (s.output.directory.empty()) broken("output.directory", "empty");
}

}  // namespace

Verdict validateSceneBytes(const std::uint8_t* data, std::size_t size) {
  static const MemoryFile file;
  file.write(data, size);
  std::optional<Result<Scene>> loaded;
  try {
    loaded.emplace(loadScene(file.path));
  } catch (const std::exception& e) {
    return {Outcome::Escaped, e.what()};
  }
  const Result<Scene>& scene = *loaded;
  if (scene.ok()) {
    checkScene(scene.value());
    return {Outcome::Accepted, ""};
  }
  const std::string& message = scene.error().message;
  checkError(file.path, message);
  const bool json = message.find("invalid JSON") != std::string::npos;
  return {json ? Outcome::InvalidJson : Outcome::Rejected, message};
}

std::size_t nestingDepth(const std::uint8_t* data, std::size_t size) {
  std::size_t depth = 0, deepest = 0;
  bool inString = false;
  for (std::size_t k = 0; k < size; ++k) {
    const char c = char(data[k]);
    if (inString) {
      if (c == '\\') ++k;
      else if (c == '"') inString = false;
    } else if (c == '"') inString = true;
    else if (c == '{' || c == '[') deepest = std::max(deepest, ++depth);
    else if ((c == '}' || c == ']') && depth > 0) --depth;
  }
  return deepest;
}

}  // namespace molten::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::size_t maxDepth = [] {
    const char* env = std::getenv("MOLTEN_FUZZ_MAX_DEPTH");
    return env && *env ? std::size_t(std::strtoull(env, nullptr, 10)) : SIZE_MAX;
  }();
  static const char* known = std::getenv("MOLTEN_FUZZ_KNOWN_EXCEPTION");
  if (molten::fuzz::nestingDepth(data, size) > maxDepth) return -1;  // -1: not kept in the corpus
  const molten::fuzz::Verdict v = molten::fuzz::validateSceneBytes(data, size);
  if (v.outcome == molten::fuzz::Outcome::Escaped && !(known && *known && v.message.find(known) != std::string::npos)) {
    std::fprintf(stderr, "fuzz_scene: exception escaped loadScene: %s\n", v.message.c_str());
    std::abort();
  }
  return 0;
}

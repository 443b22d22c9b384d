#include "pipeline/preview_hook.h"

namespace molten {

// Placeholder until the preview renderer lands: asking for a preview is an error, not a no-op.
Result<std::unique_ptr<PreviewSession>> makePreviewSession(const Scene& scene, const std::string&) {
  return Error{scene.file + ": output.preview: the preview renderer is not built yet"};
}

}  // namespace molten

#include "scene/output_keys.h"

namespace molten {

const std::vector<FieldSpec<OutputSettings>>& outputKeys() {
  using S = OutputSettings;
  // The auto rule lives in pipeline/cache_writer.h (CheckpointSchedule); results never depend on
  // this key, only which frames `--resume` can continue from (docs/reliability.md).
  static const std::vector<FieldSpec<S>> table = {
      {"checkpoint_every", &S::checkpointEvery, "frames", Range{0.0, 1e9},
       "a checkpoint every N frames, and always after a run's last frame; 0: auto, as often as keeps "
       "checkpoints within 2.5 % of the run's time (`molten run --checkpoint-every`)",
       "0 (auto)"},
  };
  return table;
}

}  // namespace molten

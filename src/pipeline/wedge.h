#pragma once
// Wedges and ensembles (docs/wedges.md): one base scene, axes of `--set` overrides, their product or
// zip as variants, each run into its own cache; local runs as child `molten run` processes, Slurm
// array jobs, and a summary (summary.csv, an inundation-probability raster on the DEM).
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/result.h"

namespace molten {

struct WedgeAxis {
  std::string key;                     ///< scene key path as `--set` takes it: "emitters.0.flow_rate"
  std::vector<nlohmann::json> values;  ///< listed, or expanded from a range or seeded random samples
};

struct SlurmSettings {
  std::string partition;          ///< "" = the cluster's default partition
  int cpusPerTask = 1;            ///< also each variant's --threads, >= 1
  std::string time = "01:00:00";  ///< per task, in sbatch's --time syntax
};

struct Wedge {
  std::string file;                     ///< the wedge file (for messages)
  std::string name;
  std::string scene;                    ///< base scene, resolved against the wedge file's folder
  std::vector<std::string> set;         ///< overrides applied to every variant, before the axes'
  std::vector<WedgeAxis> axes;
  bool zip = false;                     ///< variants = the axes side by side (else their product)
  std::string directory;                ///< root of the variant caches (relative to the working dir)
  int threads = 1;                      ///< worker threads per variant (local runs), >= 1
  std::optional<int> frames;            ///< overrides the scene's time.frames for every variant
  std::vector<std::string> columns;     ///< summary.csv figures (kSummaryColumns), in this order
  std::optional<std::string> inundation;  ///< heightfield collider of the hazard map ("" = none)
  SlurmSettings slurm;
};

/// Figures summary.csv can carry, from each variant's manifest.
inline const std::vector<std::string> kSummaryColumns = {"particles", "front_m", "solid_fraction", "emitted_volume_m3",
                                                         "shortfall", "frames", "wall_s", "step_s", "status"};

struct Variant {
  int index = 0;
  std::string name;                    ///< 003_flow_rate=0.2_time_scale=30: index, then the overrides
  std::string directory;               ///< the variant's cache
  std::vector<std::string> overrides;  ///< the axes' "key=value" assignments
  std::vector<std::string> sets() const;  ///< what `molten run --set` gets: wedge set, then overrides
  std::vector<std::string> wedgeSet;
};

/// Reads a wedge file strictly (unknown keys, wrong types, empty axes are errors naming the file and
/// the key path) and expands its axes; nothing about the scene is checked yet.
Result<Wedge> loadWedge(const std::string& file);

/// The variants of a wedge, in order (product: the first axis varies slowest).
std::vector<Variant> wedgeVariants(const Wedge& wedge);

/// Every variant loaded with its overrides and checked as `molten run` checks it (before anything
/// runs): one error line per bad variant, or per axis whose key the scene does not have.
Status validateWedge(const Wedge& wedge, const std::vector<Variant>& variants);

/// A variant's cache as its manifest says: "missing", "running", "interrupted", "diverged", "complete".
struct VariantState {
  std::string status = "missing";
  int framesWritten = 0, framesPlanned = 0;
  bool resumable = false;  ///< a checkpoint to continue from
};
VariantState variantState(const Variant& variant);

/// How a variant's run starts, from its cache's state: afresh, continuing its checkpoint, or
/// replacing a cache that has nothing to continue from.
enum class VariantStart { Fresh, Resume, Overwrite };
VariantStart variantStart(const VariantState& state);

/// The `molten run` argv of a variant (molten is the binary's path).
std::vector<std::string> variantCommand(const Wedge& wedge, const Variant& variant, const std::string& molten,
                                        int threads, VariantStart start);

/// `molten wedge plan`: the variants with their overrides, directories and states.
std::string describePlan(const Wedge& wedge, const std::vector<Variant>& variants);

struct LocalRunOptions {
  std::string molten;                   ///< path of the molten binary the variants run with
  int jobs = 1;                         ///< variants at once
  std::optional<int> threads;           ///< per variant (default: the wedge's)
  const std::atomic<bool>* stop = nullptr;  ///< Ctrl-C: stop the running variants after their frame
};
struct LocalRunResult {
  int complete = 0, failed = 0, interrupted = 0, skipped = 0;
  double wallSeconds = 0.0;
};
/// `molten wedge run`: runs the unfinished variants (resuming interrupted ones), jobs at a time,
/// printing one progress line per variant and an overall ETA to stderr.
Result<LocalRunResult> runWedgeLocally(const Wedge& wedge, const std::vector<Variant>& variants,
                                       const LocalRunOptions& options);

struct SlurmSubmitOptions {
  std::string molten;                   ///< absolute path of the molten binary on the compute nodes
  std::optional<std::string> partition, time;
  std::optional<int> cpusPerTask;
};
/// `molten wedge submit`: writes DIRECTORY/slurm/ (job script, per-task argv) and submits one
/// `sbatch --array` job of the unfinished variants. Returns the job id; on any error nothing is
/// left queued and the job files are removed.
Result<std::string> submitWedge(const Wedge& wedge, const std::vector<Variant>& variants,
                                const SlurmSubmitOptions& options);
/// `molten wedge status`: per variant the Slurm state (squeue, sacct) and the manifest's.
Result<std::string> wedgeStatus(const Wedge& wedge, const std::vector<Variant>& variants);

struct CollectResult {
  std::string summary;                  ///< summary.csv
  std::string raster, image;            ///< inundation.asc and .png ("" without a heightfield)
  int variants = 0, complete = 0;
  double maxProbability = 0.0;
};
/// `molten wedge collect`: summary.csv and, on a heightfield, the inundation probability.
Result<CollectResult> collectWedge(const Wedge& wedge, const std::vector<Variant>& variants);

}  // namespace molten

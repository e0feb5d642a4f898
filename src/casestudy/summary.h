// From the case study's per-scene rows to the paper's tables (torch-free):
// Table 1 (open loop), Table 2 (closed loop per held-out group), Table 3
// (ablations), paired bootstrap contrasts, sign-flip tests and the
// dose-response curve. Every number in tables.json is computed here from the
// rows it ships with, so a reader can recompute it.
//
// Definitions (docs/casestudy.md):
//   per model and group, over the group's held-out scenes s and replicates r:
//     collision cost    mean_s ( mean_r cost(s, r) )       the total collision cost of a scene
//     severity, pooled  Σ_s Σ_r cost(s, r) / Σ_s Σ_r frames(s, r)   (NaN without contact)
//     severity, scene   mean over scenes with contact of Σ_r cost / Σ_r frames
//     regret            mean_s ( mean_r GRM(s, r) )         GRM = AvgReg of the re-deployment
//   per method: mean ± std (ddof = 1) of those over its seeds (models).
//   contrasts: per scene, a method's value averaged over seeds and replicates
//     minus the other's; bootstrap over scenes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hindsight::casestudy {

/// One closed-loop re-deployment of one model on one held-out scene and
/// traffic replicate.
struct SceneRow {
  std::string model;   ///< "base", "high-s2", ...
  std::string method;  ///< "Base", "High-FT", ...
  std::string family;  ///< "base", "main", "ablation", "dose"
  int seed = 0;        ///< fine-tuning seed (0 for the base model)
  int dose = -1;       ///< high-regret scenes in the fine-tuning set (dose family)
  std::string group;   ///< "high" or "low": the scene's held-out stratum
  std::string scene;
  int replicate = 0;
  double collision_cost = 0.0;  ///< Σ over frames of the contact cost (closed_loop.h)
  int frames_in_collision = 0;
  double grm_mean = 0.0;  ///< AvgReg of the re-deployment's log
  double ade_m = 0.0;     ///< closed-loop ADE of the logged predictions (NaN when none)
  double fde_m = 0.0;
};

/// Open-loop errors of one model on one split.
struct OpenLoopRow {
  std::string model, method, family;
  int seed = 0;
  std::string split;  ///< "source-val", "heldout-high", "heldout-low"
  double ade_m = 0.0, fde_m = 0.0, min_ade_m = 0.0, min_fde_m = 0.0;
  long long humans = 0;
};

/// Closed-loop measures of one model on one group (the definitions above).
struct ModelMeasures {
  double collision_cost = 0.0;
  double severity_pooled = 0.0;
  double severity_scene = 0.0;
  double regret = 0.0;
  int scenes = 0;
};

/// The measures of `model` on `group`. Throws InvalidInput when it has no row.
ModelMeasures MeasureModel(const std::vector<SceneRow>& rows, const std::string& model,
                           const std::string& group);

/// Per scene of `group` (sorted by id), `measure` ("collision_cost" or
/// "regret") of the models of `method` averaged over replicates, then over
/// seeds. Scenes missing for some model are an InvalidInput.
struct SceneValues {
  std::vector<std::string> scenes;
  std::vector<double> values;
};
SceneValues MethodSceneValues(const std::vector<SceneRow>& rows, const std::string& method,
                              const std::string& group, const std::string& measure);

/// A flat table row: keys in order, each a number (NaN = null), a string or
/// a flag. What tables.json and tables.md are made of.
struct Cell {
  std::string key;
  enum class Kind { kNumber, kText, kFlag } kind = Kind::kNumber;
  double number = 0.0;
  bool count = false;  ///< a whole number (seeds, scenes, ...): written as an integer
  std::string text;
  bool flag = false;
};
using FlatRow = std::vector<Cell>;
Cell Num(std::string key, double v);
/// A number that counts something (written as a JSON integer).
Cell Count(std::string key, double n);
Cell Text(std::string key, std::string v);
Cell Flag(std::string key, bool v);
/// The cell `key` of `row`, or nullptr.
const Cell* Find(const FlatRow& row, const std::string& key);

/// Everything the tables show.
struct Tables {
  std::vector<FlatRow> table1;         ///< method × split
  std::vector<FlatRow> table2;         ///< group × method
  std::vector<FlatRow> table3;         ///< group × ablation (one seed)
  std::vector<FlatRow> contrasts;      ///< bootstrap CIs of differences
  std::vector<FlatRow> tests;          ///< sign-flip permutation tests
  std::vector<FlatRow> dose_response;  ///< high scenes in the set → collision cost
  double dose_base = 0.0;              ///< the base model's collision cost on held-out high
};

struct SummaryOptions {
  int bootstrap_resamples = 10000;
  std::uint64_t seed = 1;
  int set_size = 20;  ///< the dose curve's x = set_size is High-FT, 0 is Random-FT
  std::vector<int> dose = {0, 5, 10, 20};
};

/// The tables from the rows, with the paper's numbers beside ours where the
/// paper has them (paper_* keys). Pure and deterministic.
Tables Summarize(const std::vector<SceneRow>& rows, const std::vector<OpenLoopRow>& open_loop,
                 const SummaryOptions& options);

/// The paper's numbers (CoRL 2024, Tables 1-3), NaN where it gives none.
struct PaperClosedLoop {
  double collision_cost, severity, regret;
};
PaperClosedLoop PaperTable2(const std::string& group, const std::string& method);
PaperClosedLoop PaperTable3(const std::string& group, const std::string& ablation);
/// Best-seed ADE / FDE of Table 1 on "source-val" (the paper: nuScenes),
/// "heldout-high", "heldout-low".
std::pair<double, double> PaperTable1(const std::string& method, const std::string& split);

}  // namespace hindsight::casestudy

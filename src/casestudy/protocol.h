// The fine-tuning case study's protocol (the paper's §6): its options, the
// methods it compares and the fine-tuning jobs they need, as plain data
// (torch-free). case_study.h runs them; summary.h turns their per-scene rows
// into the paper's tables. docs/casestudy.md explains every choice.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "casestudy/splits.h"

namespace hindsight::casestudy {

/// Options of `hindsight casestudy`. The defaults are the paper's protocol
/// at N = 96; the powered variant is scenes = 480, holdout 20 + 80,
/// all_size = 76, replicates = 2.
struct CaseStudyOptions {
  // The deployment suite the base predictor is deployed on.
  std::string suite = "default";  ///< scenario suite (scenarios.h SuiteNames)
  int scenes = 96;                ///< N, >= 4
  std::uint64_t seed = 1;         ///< suite seed
  /// Driver behavior of the deployment: "deployment-hard", the harder shift
  /// that leaves enough failures to learn from (docs/casestudy.md, "The tail").
  std::string behavior = "deployment-hard";
  double duration_s = 20.0;  ///< scene length (s)
  // Failure set and hold-out.
  double top = 0.2;              ///< failure set: the top fraction by AvgReg, in (0, 1)
  int holdout_high = -1;         ///< held-out failure scenes; -1 = ScaledHoldout(scenes).high
  int holdout_low = -1;          ///< held-out other scenes; -1 = ScaledHoldout(scenes).low
  std::uint64_t split_seed = 1;  ///< seed of the stratified hold-out draw
  // Fine-tuning sets (from the pool: the scenes not held out).
  int set_size = 20;                       ///< scenes in Low, Random, High (and the dose mixes)
  int all_size = 0;                        ///< scenes in All; 0 = the whole pool
  std::vector<int> dose = {0, 5, 10, 20};  ///< high-regret scenes per dose-response set
  bool ablations = true;                   ///< WstReg, High +div, High +col,+div (seed 1 only)
  // Fine-tuning recipe (the paper's).
  int seeds = 3;  ///< fine-tuning seeds per method, >= 1
  int epochs = 25;
  double lr = 5e-5;  ///< constant
  int batch_size = 32;
  /// Parameter groups that train (learned/predictor/training.h); "auto" = the single
  /// group whose share of the parameters is closest to the paper's 8.5 %.
  std::string unfreeze = "auto";
  // Re-deployment.
  int replicates = 5;  ///< traffic replicates per held-out scene (replicate 0 = the scene)
  // Open loop (Table 1).
  std::string source_data;           ///< store of source scenes (validation split); "" = skip
  double source_val_fraction = 0.1;  ///< as given to train-predictor
  std::uint64_t source_split_seed = 0;
  // Statistics.
  int bootstrap_resamples = 10000;
  std::uint64_t stats_seed = 1;
  double tail_grm_threshold = 0.01;  ///< "tail": scenes with GRM above this or a collision
  int threads = 0;                   ///< workers (0 = all cores); each uses one torch thread
  std::string title;                 ///< shown in the tables ("" = from scenes)

  /// Empty when valid, else "scenes = 2: must be >= 4" (the first broken rule).
  std::string Validate() const;
  /// The hold-out sizes in force (the explicit ones or ScaledHoldout).
  HoldoutSizes Holdout() const;
};

/// One fine-tuning job: a model the study trains and then deploys.
struct FineTuneJob {
  std::string model;   ///< file stem and row key, e.g. "high-s2"
  std::string method;  ///< display name, e.g. "High-FT"
  std::string family;  ///< "main", "ablation" or "dose"
  int seed = 1;
  int dose = -1;                    ///< high-regret scenes in the set (dose jobs; -1 otherwise)
  std::string loss = "pred";        ///< learned::LossWeights::Parse list
  std::vector<std::string> scenes;  ///< the fine-tuning set, pool order
};

/// The method names, in table order.
inline constexpr const char* kBase = "Base";
inline constexpr const char* kLow = "Low-FT";
inline constexpr const char* kRandom = "Random-FT";
inline constexpr const char* kHigh = "High-FT";
inline constexpr const char* kHighFlagged = "High-FT (flagged only)";
inline constexpr const char* kAll = "All-FT";
inline constexpr const char* kWst = "WstReg";
inline constexpr const char* kHighDiv = "High +div";
inline constexpr const char* kHighColDiv = "High +col,+div";

/// The display name of a dose-response set: "High 5 + Random 15".
std::string DoseMethod(int high, int total);

/// What the split and the ranking give the set construction.
struct StudyInputs {
  Split split;                             ///< held-out high / low and the pool (AvgReg rank order)
  std::vector<std::string> flagged;        ///< the failure set (top `top` by AvgReg), rank order
  std::vector<std::string> pool_by_worst;  ///< the pool in WstReg rank order
};

/// Every fine-tuning job of the study, in a fixed order (main methods by
/// seed, then ablations, then dose mixes). Pure: the same inputs and options
/// give the same jobs. Random and the dose mixes re-draw their random part
/// per seed (DeriveSeed(split_seed, stream + seed)); All draws all_size
/// scenes per seed when all_size > 0. Dose mixes of 0 and set_size are the
/// Random and High jobs themselves and are not repeated. Throws InvalidInput
/// when a set needs more scenes than the pool has.
std::vector<FineTuneJob> PlanJobs(const StudyInputs& inputs, const CaseStudyOptions& options);

}  // namespace hindsight::casestudy

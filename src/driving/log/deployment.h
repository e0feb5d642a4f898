// The in-memory deployment log: one scene of hindsight.deployment/1
// (docs/method.md §4.1). Every module that reads logs (scoring, rendering, training)
// sees this type; the io module turns it into JSON and SQLite and back.
#pragma once

#include <concepts>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/types.h"
#include "driving/map/road_map.h"
#include "storage/field_error.h"  // HasControlCharacter, the id rule of every log

namespace hindsight {

/// The format name this model reads and writes.
inline constexpr const char* kDeploymentFormat = "hindsight.deployment/1";

/// Exact (bitwise-value) equality of the plain value types of core/types.h,
/// which declares no comparisons; the defaulted `operator==` of the model
/// below needs them. A template on purpose: should core/types.h gain its own
/// (non-template) `operator==`, that one wins overload resolution and this
/// one is simply unused, so the two cannot collide.
template <typename T>
requires std::same_as<T, Point2> || std::same_as<T, State> || std::same_as<T, BoxSize>
constexpr bool operator==(const T& a, const T& b) {
  if constexpr (std::same_as<T, Point2>) {
    return a.x_m == b.x_m && a.y_m == b.y_m;
  } else if constexpr (std::same_as<T, State>) {
    return a.x_m == b.x_m && a.y_m == b.y_m && a.heading_rad == b.heading_rad &&
           a.speed_mps == b.speed_mps;
  } else {
    return a.length_m == b.length_m && a.width_m == b.width_m;
  }
}

/// One agent and its observed states at the simulation rate.
struct Agent {
  std::string id;
  std::string type = "vehicle";  ///< "vehicle", "pedestrian", ... (free text)
  BoxSize size;                  ///< length along the heading, width across (m)
  bool is_ego = false;
  /// Row r is the state at simulation step r (rows.size() may differ between
  /// agents). A row with observed[r] == 0 was `null` in the log; its values
  /// are zero and must not be read.
  std::vector<State> rows;
  std::vector<std::uint8_t> observed;

  std::size_t num_rows() const { return rows.size(); }
  /// True when the agent has an observed state at `step` (any integer).
  bool ObservedAt(std::int64_t step) const {
    return step >= 0 && static_cast<std::size_t>(step) < rows.size() && observed[step] != 0;
  }
  /// The observed window of `count` steps starting at `first_step` (for a
  /// replan's horizon: first_step = step + 1): (*states)[i] is the row at
  /// first_step + i, (*mask)[i] == 1 where observed (unobserved rows are zero).
  void Window(std::int64_t first_step, int count, std::vector<State>* states,
              std::vector<std::uint8_t>* mask) const {
    states->assign(static_cast<std::size_t>(count), State{});
    mask->assign(static_cast<std::size_t>(count), 0);
    for (int i = 0; i < count; ++i) {
      if (ObservedAt(first_step + i)) {
        (*states)[i] = rows[first_step + i];
        (*mask)[i] = 1;
      }
    }
  }
  bool operator==(const Agent&) const = default;
};

/// The predicted futures of one human, for the executed candidate:
/// `num_modes` modes of `horizon` positions each, with probabilities.
struct HumanPrediction {
  int agent = -1;  ///< index into Deployment::agents (never the ego)
  int num_modes = 0;
  int horizon = 0;
  std::vector<double> probs;  ///< [num_modes]
  std::vector<Point2> modes;  ///< [num_modes, horizon] row-major: row h is step + h + 1

  const Point2& at(int mode, int h) const {
    return modes[static_cast<std::size_t>(mode) * horizon + h];
  }
  bool operator==(const HumanPrediction&) const = default;
};

/// One replanning step: the candidate set, the executed candidate, what the
/// planner predicted for it.
struct Replan {
  std::int64_t step = 0;   ///< simulation step of the replan (row index of `states`)
  int num_candidates = 0;  ///< K >= 1
  int horizon = 0;         ///< H >= 1
  /// [K, H] row-major; row h (0-based) is the planned ego state at step + h + 1.
  std::vector<State> candidates;
  int executed = 0;  ///< index in [0, K)
  /// In the order of Deployment::agents; may be empty.
  std::vector<HumanPrediction> predictions;
  /// The executed candidate's reward under each predicted joint mode (TRFD);
  /// nullopt when the log has none.
  std::optional<std::vector<double>> predicted_rewards;

  const State& candidate(int k, int h) const {
    return candidates[static_cast<std::size_t>(k) * horizon + h];
  }
  bool operator==(const Replan&) const = default;
};

/// Name and parameters of the reward the scene is scored with.
struct RewardSpec {
  std::string name;
  /// In file order; values are numbers.
  std::vector<std::pair<std::string, double>> params;
  bool operator==(const RewardSpec&) const = default;
};

/// One scene of a deployment.
struct Deployment {
  std::string scene;
  double dt_s = 0.1;
  std::int64_t seed = 0;
  RoadMap map;
  std::vector<Agent> agents;
  RewardSpec reward;
  std::vector<Replan> replans;
  /// Optional (JSON "closed_loop", absent when empty): measures of the
  /// closed-loop run that produced the log, name -> value in file order, e.g.
  /// frames_in_collision, total_collision_cost (docs/format.md lists the
  /// simulator's). Never used by scoring.
  std::vector<std::pair<std::string, double>> closed_loop;
  /// Optional (JSON "provenance", absent when empty): where the log came
  /// from, key -> text in file order (simulator, suite, template, behavior,
  /// predictor, planner settings). Never used by scoring.
  std::vector<std::pair<std::string, std::string>> provenance;

  /// Index of the agent with `is_ego` (the first one; Validate ensures one).
  int ego_index() const;
  /// Index of the agent with this id, or -1.
  int FindAgent(const std::string& id) const;
  bool operator==(const Deployment&) const = default;
};

/// Checks every rule of docs/method.md §4.1 that the in-memory model can break and
/// throws InvalidInput with "<source>: scene "<id>": <field> = <value>: <rule>"
/// for the first one broken (field paths as in the JSON, e.g.
/// `replans[3].executed`). `source` names the file or store it came from.
/// Rules: non-empty scene id; dt_s > 0; lane ids unique and non-empty, >= 1
/// finite centreline point, width_m > 0, left/right/successors name lanes of
/// the map, speed_limit_mps > 0 when present; agent ids unique and non-empty,
/// length_m, width_m > 0, exactly one ego, one mask entry per row, observed
/// rows finite; reward name non-empty, params unique and finite; per replan:
/// 0 <= step < ego rows, ego observed at step, K >= 1, H >= 1, K*H finite
/// candidate rows, executed in [0, K), predictions for non-ego agents, unique
/// and in agents order, each >= 1 mode of exactly H rows with one finite
/// probability >= 0 per mode, finite predicted_rewards; every value within
/// LogLimits; a scene id without control characters (line breaks, tabs).
/// Valid (not errors): empty lanes, agents never observed (or with no rows),
/// replans without predictions or predicted_rewards, horizons past the end of
/// the log, unobserved rows of non-ego agents. Optional closed_loop names are
/// unique and non-empty with finite values; provenance keys unique, non-empty. Whether
/// `reward.name` is a registered reward taking these params is checked by the
/// readers and the store (driving/io/scene_rules.h ValidateScene), which see the registry.
void ValidateDeployment(const Deployment& d, const std::string& source);

/// Bounds of the values a log may hold (docs/format.md "Limits"): far
/// beyond any robot's world, and within what the reward's arithmetic takes,
/// so that a log that validates is always scorable (no reward or choice
/// probability overflows to ±inf or NaN).
struct LogLimits {
  static constexpr double kMaxCoordinateM = 1e7;       ///< |x|, |y|: 10 000 km, any projected map
  static constexpr double kMaxHeadingRad = 1e6;        ///< |heading| (wrapped where used)
  static constexpr double kMaxSpeedMps = 1e3;          ///< |speed|: 3 600 km/h
  static constexpr double kMaxSizeM = 1e3;             ///< agent length and width, lane width
  static constexpr double kMinDtS = 1e-4;              ///< dt_s: 10 kHz
  static constexpr double kMaxDtS = 1e4;               ///< dt_s: under three hours a step
  static constexpr double kMaxRewardParam = 1e6;       ///< |reward.params.*|
  static constexpr double kMaxPredictedReward = 1e15;  ///< |predicted_rewards[*]|
  /// Agents in one scene: a crowd of 10⁴ is far beyond any sensor's range.
  static constexpr std::size_t kMaxAgents = 10'000;
  /// Bytes of one scene's JSON document (a .json file, one JSON Lines line):
  /// the reader holds the document's tree in memory, about 13 times its
  /// size, so this bounds a reader's memory near 1 GB. A 20 s scene of 100
  /// candidates over 30 steps and 12 humans is about 10 MiB; a longer log is
  /// several scenes.
  static constexpr std::size_t kMaxDocumentBytes = std::size_t{64} << 20;
};

/// True when `text` is well-formed UTF-8 (no stray or truncated sequence, no
/// overlong form, no surrogate, nothing above U+10FFFF): every string of a
/// log is, since JSON text is Unicode and a store's text must export.
bool IsUtf8(std::string_view text);

/// Formats a field error in the house style (used by the parsers too):
///   "<source>: scene "<scene>": <field> = <value>: <rule>"
/// (storage/field_error.h's FieldError with the subject `scene "<scene>"`).
std::string FieldErrorMessage(const std::string& source, const std::string& scene,
                              const std::string& field, const std::string& value,
                              const std::string& rule);

}  // namespace hindsight

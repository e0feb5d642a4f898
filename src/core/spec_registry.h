// A registry of things made from a one-string "spec", so the CLI, the logs and
// the libraries name a predictor or a sampler the same way. A spec is a
// built-in name ("cv") or "<prefix>:<argument>" for a registered family
// ("learned:base.pt"): split at the first ':', the argument may be empty and
// may contain ':'. Families are registered at start-up by the modules that
// implement them (a higher module registers into a lower one's registry, so
// dependencies stay one-way). Thread-safe: registration may race with lookups
// from worker threads; makers run outside the lock (a maker may load a model).
#pragma once

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace hindsight {

template <typename Made>
class SpecRegistry {
 public:
  /// Makes the thing from the argument of a spec (empty for a built-in name).
  using Maker = std::function<Made(const std::string& argument)>;

  /// `kind` names the things in messages ("predictor", "sampler");
  /// `builtins` are (name, maker) pairs whose names contain no ':'.
  SpecRegistry(std::string kind, std::vector<std::pair<std::string, Maker>> builtins)
      : kind_(std::move(kind)) {
    for (auto& [name, maker] : builtins) {
      HINDSIGHT_CHECK(!name.empty() && name.find(':') == std::string::npos && maker);
      builtins_.emplace(std::move(name), std::move(maker));
    }
  }

  /// Registers the family "<prefix>:<argument>". Throws InvalidInput when
  /// `prefix` is empty, contains ':', is a built-in name, or `maker` is
  /// empty. Registering a prefix again replaces its maker.
  void Register(const std::string& prefix, Maker maker) {
    if (prefix.empty()) ThrowInvalid("{} prefix \"\": must not be empty", kind_);
    if (prefix.find(':') != std::string::npos)
      ThrowInvalid("{} prefix \"{}\": must not contain ':'", kind_, prefix);
    if (builtins_.count(prefix) != 0)
      ThrowInvalid("{} prefix \"{}\": is a built-in {} name", kind_, prefix, kind_);
    if (!maker) ThrowInvalid("{} prefix \"{}\": maker is empty", kind_, prefix);
    std::lock_guard<std::mutex> lock(mutex_);
    families_[prefix] = std::move(maker);
  }

  /// The known specs, sorted: the built-in names, then "<prefix>:" per family.
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& [name, maker] : builtins_) names.push_back(name);
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [prefix, maker] : families_) names.push_back(prefix + ":");
    return names;
  }

  /// Makes the thing `spec` names. Throws InvalidInput for an unknown spec,
  /// e.g. `unknown predictor "x" (known: cv, idm, learned:<argument>)`, and
  /// whatever the maker throws for its argument.
  Made Make(const std::string& spec) const {
    if (const auto it = builtins_.find(spec); it != builtins_.end()) return it->second("");
    const std::size_t colon = spec.find(':');
    if (colon != std::string::npos) {
      Maker maker;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        const auto it = families_.find(spec.substr(0, colon));
        if (it != families_.end()) maker = it->second;
      }
      if (maker) return maker(spec.substr(colon + 1));
    }
    std::vector<std::string> known = Names();
    for (std::string& k : known) {
      if (k.back() == ':') k += "<argument>";
    }
    ThrowInvalid("unknown {} \"{}\" (known: {})", kind_, spec, fmt::join(known, ", "));
  }

 private:
  std::string kind_;
  std::map<std::string, Maker> builtins_;  // immutable after construction
  mutable std::mutex mutex_;
  std::map<std::string, Maker> families_;
};

}  // namespace hindsight

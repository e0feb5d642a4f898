// The report's "Responsible agents" section (`hindsight report --explain
// FILE`): the replans `hindsight explain --json` explained (format
// hindsight.explain/1, driving/sim/explain.h writes it), one table row each:
// the scene, its step, GRM and RM, the log-based top contributor and its
// share of RM, the GRM-dominant agent, and the causal re-plan's responsible
// agent with how far its correction lowers RM; then how often the two
// agree. HTML only (the page's styles), no scripts.
#pragma once

#include <map>
#include <string>

namespace hindsight {

/// The section [explain, explain-table] from the JSON text `json` of file
/// `path` (named in errors); `scene_pages` links a scene to its page when
/// present. Throws InvalidInput "<path>: not a hindsight.explain/1 file" or
/// naming the field that is missing.
std::string RenderExplainSection(const std::string& json, const std::string& path,
                                 const std::map<std::string, std::string>& scene_pages = {});

}  // namespace hindsight

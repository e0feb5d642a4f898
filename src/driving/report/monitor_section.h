// The runtime-monitor section of the dataset report (`hindsight report
// --monitor EVAL.json`, docs/monitor.md): the ranking measures of the
// monitor and its baselines as a table and an AUROC chart with the bootstrap
// intervals, the lead times before collisions and the feature importances.
#pragma once

#include <string>

#include "driving/monitor/evaluation.h"

namespace hindsight {

/// The section `<section id="monitor-N">` (N = `index`, from 1) for one
/// evaluation of `hindsight monitor eval --out`: well-formed XHTML.
std::string RenderMonitorSection(const MonitorEvaluation& e, int index);

/// Reads an evaluation file; IoError / InvalidInput naming the path.
MonitorEvaluation ReadMonitorEvaluation(const std::string& path);

}  // namespace hindsight

#include "metrics/aggregate.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hindsight {

StepAggregate AggregateSteps(std::span<const double> per_step) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  StepAggregate out{kNaN, kNaN, 0};
  double sum = 0.0;
  for (double v : per_step) {
    if (std::isnan(v)) continue;
    sum += v;
    out.wst = out.count == 0 ? v : std::max(out.wst, v);
    ++out.count;
  }
  if (out.count > 0) out.avg = sum / out.count;
  return out;
}

double MeanIgnoringNaN(std::span<const double> values) { return AggregateSteps(values).avg; }

double MaxIgnoringNaN(std::span<const double> values) { return AggregateSteps(values).wst; }

}  // namespace hindsight

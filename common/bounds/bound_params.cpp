// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/bound_params.h"

#include <cmath>

namespace caustics::bounds {

std::optional<BoundParamProblem> check_bound_params(const BoundParams& p) {
    const auto finite = [](double x) { return std::isfinite(x); };
    if (!finite(p.alpha) || !(p.alpha > 1.0))
        return BoundParamProblem{"alpha", "must be > 1"};
    if (!finite(p.sigma) || !(p.sigma > 0.0))
        return BoundParamProblem{"sigma", "must be > 0"};
    if (!finite(p.min_box) || !(p.min_box > 0.0) || p.min_box > 1.0)
        return BoundParamProblem{"min_box", "must be in (0, 1]"};
    if (!finite(p.tolerance) || !(p.tolerance >= 0.0))
        return BoundParamProblem{"tolerance", "must be >= 0"};
    if (!finite(p.sign_split_min_area) || !(p.sign_split_min_area >= 0.0))
        return BoundParamProblem{"sign_split_min_area", "must be >= 0"};
    if (!finite(p.min_irradiance_floor) || !(p.min_irradiance_floor > 0.0))
        return BoundParamProblem{"min_irradiance_floor", "must be > 0"};
    if (p.max_nodes_per_triangle < 1)
        return BoundParamProblem{"max_nodes_per_triangle", "must be >= 1"};
    return std::nullopt;
}

}  // namespace caustics::bounds

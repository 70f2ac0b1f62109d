// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/bound_params.h"

#include <cmath>
#include <cstdio>
#include <type_traits>

namespace caustics::bounds {
namespace {

std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

// Returns "must be ..." for the range of `info` ("must be > 1", "must be in (0, 1]").
std::string rule(const BoundParamInfo& info) {
    if (std::isfinite(info.hi))
        return "must be in " + std::string(info.lo_open ? "(" : "[") + number(info.lo) + ", " +
               number(info.hi) + "]";
    return std::string("must be ") + (info.lo_open ? "> " : ">= ") + number(info.lo);
}

}  // namespace

BoundParams bound_params_of(const scene::Scene& scene) {
    BoundParams p;
    for_each_bound_param(p, [&](const BoundParamInfo& info, auto& value) {
        if constexpr (std::is_floating_point_v<std::remove_reference_t<decltype(value)>>)
            if (info.scene_field)
                value = scene.caustics.*info.scene_field;
    });
    return p;
}

std::optional<BoundParamProblem> check_bound_params(const BoundParams& p) {
    std::optional<BoundParamProblem> out;
    for_each_bound_param(p, [&](const BoundParamInfo& info, const auto& value) {
        const double x = static_cast<double>(value);
        const bool ok = std::isfinite(x) && (info.lo_open ? x > info.lo : x >= info.lo) &&
                        x <= info.hi;
        if (!ok && !out)
            out = BoundParamProblem{info.name, rule(info)};
    });
    return out;
}

Result<void> validate_bound_params(const BoundParams& p, const std::string& prefix) {
    if (const auto problem = check_bound_params(p))
        return fail(ErrorCode::invalid_argument, prefix + problem->field + ": " + problem->rule);
    return {};
}

}  // namespace caustics::bounds

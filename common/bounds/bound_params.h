// SPDX-License-Identifier: Apache-2.0
// Parameters of the quadtree bounder (ALGORITHM-precompute §6, §8) and the stored
// marker for "no finite bound".
#pragma once

#include <limits>
#include <optional>
#include <string>

namespace caustics::bounds {

// Stored in place of a bound that could not be established (a caustic fold, a
// vanishing denominator at the minimum box size, a sub-domain whose injectivity could
// not be certified). It is >= every finite float, so P_T = min(gamma * B, 1) = 1: the
// renderer always samples such a tuple, which keeps the estimator unbiased. (The
// reference code stores a cap AM = 1e3 instead, which under-bounds near folds, §11.6.)
inline constexpr double k_unbounded = std::numeric_limits<float>::max();

struct BoundParams {
    // alpha: split while max/min of the irradiance bound over a box exceeds this.
    double alpha = 2.0;
    // sigma: no irradiance-driven split once the box's position bound covers at most
    // this fraction of the receiver (receiver (u, v) area units).
    double sigma = 1e-4;
    // Minimum box side in barycentric units (depth cap: 1e-4 gives depth 14).
    double min_box = 1e-4;
    // tau: allowed overshoot of a box beyond u + v = 1 and of its position bound beyond
    // [0, 1]^2 before a split is forced (efficiency only; never affects soundness).
    double tolerance = 0.5;
    // Boxes smaller than this (barycentric area) are not split to resolve a validity
    // sign; they are kept whole, which is conservative (reference: 1e-4, §6.2).
    double sign_split_min_area = 1e-4;
    // Floor of the minimum irradiance in the alpha ratio (avoids 0/0; reference Am).
    double min_irradiance_floor = 1e-12;
    // Hard cap on quadtree nodes per triangle (and per pass): when reached, the
    // remaining boxes become leaves with their current (conservative) bounds.
    long max_nodes_per_triangle = 2'000'000;
};

// A bound parameter that breaks its rule: the field name as in BoundParams ("alpha")
// and the rule it breaks ("must be > 1").
struct BoundParamProblem {
    std::string field;
    std::string rule;
};

// The rules of the bound parameters, in one place (issue 14, defect 7): the scene
// parser checks "caustics.*" with it and the cache service its precompute requests
// ("params.*"), so a scene the parser accepts is never refused by the service.
//   alpha > 1 (the max/min ratio is >= 1: alpha <= 1 would split every box down to
//   min_box), sigma > 0, min_box in (0, 1] (a barycentric side), tolerance >= 0,
//   sign_split_min_area >= 0, min_irradiance_floor > 0, max_nodes_per_triangle >= 1;
//   every value finite. Returns the first broken rule, or nullopt.
std::optional<BoundParamProblem> check_bound_params(const BoundParams& p);

}  // namespace caustics::bounds

// SPDX-License-Identifier: Apache-2.0
// The rigorous root search of one half-vector sub-problem (ALGORITHM-render §5):
// breadth-first interval exclusion of (u, v) boxes of the unit square, Krawczyk
// isolation, leaves as Newton starts; and the Newton polish both solvers share.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "common/solve/solve_math.h"

namespace caustics::solve::detail {

struct Box {
    double u0 = 0.0, v0 = 0.0, side = 1.0;
};

struct Start {
    double u = 0.0, v = 0.0;
    bool isolated = false;
    Box box;
    std::array<double, 4> y{};  // Krawczyk preconditioner (isolated boxes)
};

// Returns the Newton starts of sub-problem (p, rule): isolated boxes (exactly one root,
// Krawczyk) and unresolved leaves; every other box of [0, 1]^2 is proven root-free
// (outward-rounded intervals). Counts boxes into st (work_exceeded past max_boxes).
// skip_square: start from the square's four quarters (for a caller that knows the test
// of the whole square would fail, e.g. its interval Jacobian is singular).
std::vector<Start> interval_search(const Problem& p, const SideRule& rule,
                                   const SolveOptions& options, SolveStats& st,
                                   bool skip_square = false);

// Newton on F(u, v) = 0 from s; nullopt when it does not converge (an isolated start
// falls back to the simplified iteration, whose result the trace test judges).
std::optional<std::array<double, 2>> newton(const Problem& p, const Start& s,
                                            int max_iterations);

}  // namespace caustics::solve::detail

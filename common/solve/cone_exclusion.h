// SPDX-License-Identifier: Apache-2.0
// Cheap exclusion of a whole triangle from a half-vector sub-problem by direction cones
// (issue 10): most sampled tuples of a lookup have no path, and this test proves it for
// most of them in a few dozen double operations instead of an interval search.
#pragma once

#include "common/solve/solve_math.h"

namespace caustics::solve::detail {

// Returns true when no point of the triangle (enlarged by a relative 1e-6 about its
// centroid, so roots within SolveOptions::inside_slack of its edges are covered) can be
// an admissible root of sub-problem p under `rule`. False means "not proven": the caller
// searches. Argument (cone_exclusion.cpp): over the triangle, n(u, v), a = pL - x1 and
// b = x2 - x1 are convex combinations of their corner values, so their directions lie in
// circular cones (axis, half-angle < pi/2) around the corner directions; a root needs
// h = ci a^ + co b^ parallel to +-n and the side signs of `rule`, both of which the cones
// can rule out for every point at once.
bool cone_excludes(const Problem& p, const SideRule& rule);

}  // namespace caustics::solve::detail

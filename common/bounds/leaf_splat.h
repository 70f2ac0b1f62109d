// SPDX-License-Identifier: Apache-2.0
// The splat shared by the one- and two-bounce bounders: quadtree leaves (a rectangle of
// receiver cells, a bound, a sub-domain group) to per-cell bounds of the SUM of E over
// all paths of one tuple (ALGORITHM-precompute §7.1, with the sum over certified
// sub-domains of docs/BOUNDS.md instead of the reference's max).
#pragma once

#include <cstdint>
#include <vector>

#include "common/math/interval.h"

namespace caustics::bounds {

// One (cell, bound) pair of a tuple: the bound of the sum of E over all of the tuple's
// admissible paths to any point of cell (i, j).
struct CellBound {
    std::int32_t i = 0;
    std::int32_t j = 0;
    double bound = 0.0;
};

// A leaf's cell rectangle [i0, i1] x [j0, j1] (inclusive), bound and group. Leaves of
// one group lie in one sub-domain on which the map is injective (at most one path per
// receiver point); every other leaf has a group of its own.
struct SplatLeaf {
    long group = 0;
    int i0 = 0, i1 = -1, j0 = 0, j1 = -1;
    double value = 0.0;
};

// Cells touched by the closed range [lo, hi] of one receiver coordinate, widened by one
// ulp for the product's rounding; false when it misses [0, 1].
bool cell_span(const math::Interval& r, int res, int* first, int* last);

// Per cell: the sum over groups of the max value among the group's leaves touching the
// cell, rounded up and capped at k_unbounded. Sorts `leaves` by group. Cells are in no
// particular order. Requires res <= 4096 (per-thread dense scratch grids).
std::vector<CellBound> splat_leaves(std::vector<SplatLeaf>& leaves, int res);

}  // namespace caustics::bounds

// SPDX-License-Identifier: Apache-2.0
// The per-triangle quadtree (ALGORITHM-precompute §6.1) and the splat of its leaves to
// the receiver grid, with bounds that hold for several paths per tuple.
#pragma once

#include <cstdint>
#include <vector>

#include "common/bounds/bound_params.h"
#include "common/bounds/chain_polynomials.h"
#include "common/bounds/leaf_splat.h"
#include "common/geometry/receiver.h"
#include "common/scene/effects.h"

namespace caustics::bounds {

// What one triangle's quadtree did (summed into --stats).
struct TriangleStats {
    long nodes = 0;                 // boxes analysed
    long leaves = 0;                // boxes splatted
    long discarded = 0;             // boxes with no admissible point on the receiver
    long unbounded_leaves = 0;      // leaves with no finite irradiance bound
    long unresolved_leaves = 0;     // leaves whose position bound is the whole receiver
    long certified_groups = 0;      // sub-domains certified injective
    long uncertified_leaves = 0;    // leaves outside any certified sub-domain
    long node_cap_hits = 0;         // passes stopped by max_nodes_per_triangle
    int max_depth = 0;

    TriangleStats& operator+=(const TriangleStats& o);
};

// The chain-specific inputs of one triangle.
struct TriangleJob {
    SpecularTriangle triangle;
    scene::Chain chain = scene::Chain::R;  // R or T
    double ior = 1.5;                      // T only
};

// Bounds the irradiance that `job` can deliver to each cell of the res x res grid of
// `receiver` from a unit-intensity point light at `light`. Within a sub-domain certified
// injective (||J0^-1 J - I|| < 1 on a convex box) a point receives at most one path, so
// a cell's bound is the sum over certified sub-domains (and uncertified leaves) of the
// max leaf bound among their leaves touching the cell. Cells are in no particular order.
std::vector<CellBound> bound_triangle(const TriangleJob& job, const Vec3& light,
                                      const geometry::Receiver& receiver, int res,
                                      const BoundParams& params, TriangleStats* stats);

// Same, with the max-only splat of the reference (§7.1): bounds ONE path per tuple, not
// their sum (§11.5). For measurements only; never used for tables.
std::vector<CellBound> bound_triangle_max_only(const TriangleJob& job, const Vec3& light,
                                               const geometry::Receiver& receiver, int res,
                                               const BoundParams& params,
                                               TriangleStats* stats);

}  // namespace caustics::bounds

// SPDX-License-Identifier: Apache-2.0
// Conservative position and irradiance bounds of one ordered triangle pair of a
// two-bounce chain (RR, RT, TR, TT; ALGORITHM-two-bounce §1, §2.1, §5), the two-vertex
// counterpart of triangle_bounder.h. Method (docs/BOUNDS.md "Two-bounce chains"): a
// quadtree over T1's (u1, v1); per box, interval arithmetic with forward-mode interval
// derivatives in mean-value form over the exact composite map (no polynomial degree
// reduction, square roots enclosed exactly).
#pragma once

#include <vector>

#include "common/bounds/bound_params.h"
#include "common/bounds/chain_polynomials.h"
#include "common/bounds/leaf_splat.h"
#include "common/geometry/receiver.h"
#include "common/scene/effects.h"

namespace caustics::bounds {

// One ordered pair: `first` is vertex 1 (light side), `second` vertex 2 (receiver
// side). The chain's letters give the events (R at conductors, T at dielectrics); ior1
// and ior2 are the objects' indices of refraction (T vertices only).
struct PairJob {
    SpecularTriangle first, second;
    scene::Chain chain = scene::Chain::TT;  // RR, RT, TR or TT
    double ior1 = 1.5, ior2 = 1.5;
    // True: paths reaching the receiver's back side (d2 . (eu x ev) >= 0) are not
    // admissible (a one-sided receiver) and boxes holding only such paths are discarded.
    // False (default) keeps them: conservative for either kind of receiver.
    bool receiver_one_sided = false;
};

// What one pair's quadtree did (summed into --stats).
struct PairStats {
    long pairs = 0;               // pairs bounded
    long skipped = 0;             // pairs skipped outright (degenerate, coplanar, h = 0)
    long nodes = 0;               // boxes analysed (all passes)
    long leaves = 0;              // boxes splatted
    long discarded = 0;           // boxes with no admissible point on the receiver
    long unbounded_leaves = 0;    // leaves with no finite irradiance bound
    long unresolved_leaves = 0;   // leaves whose position bound is the whole receiver
    long certified_groups = 0;    // sub-domains certified injective
    long uncertified_leaves = 0;  // leaves outside any certified sub-domain
    long node_cap_hits = 0;       // passes stopped by max_nodes_per_triangle
    long saturated = 0;           // pairs stopped early: an unbounded leaf covers the grid
    int max_depth = 0;

    PairStats& operator+=(const PairStats& o);
};

// Bounds, per cell of the res x res grid of `receiver`, the irradiance that every
// admissible path light -> x1 (job.first) -> x2 (job.second) -> receiver point delivers
// to it from a unit-intensity point light at `light` (Fresnel and visibility 1), summed
// over the pair's paths: within a sub-domain certified injective (Gale-Nikaido, as
// bound_triangle) a receiver point has at most one path, so a cell's bound is the sum
// over sub-domains (and uncertified leaves, which get k_unbounded) of the max leaf bound
// touching it; each orientation pass of a T vertex (entering / exiting) adds its own.
// Every cell an admissible path can reach has an entry; k_unbounded marks "no finite
// bound". Cells are in no particular order. Returns no cells for: a degenerate T1, T2
// or receiver, a light in T1's plane (h = 0: no flux), an all-zero normal field, and a
// T1 lying in T2's plane up to rounding (then tau1 = 0 or the ray runs inside the
// plane: no admissible path; docs/BOUNDS.md).
std::vector<CellBound> bound_pair(const PairJob& job, const Vec3& light,
                                  const geometry::Receiver& receiver, int res,
                                  const BoundParams& params, PairStats* stats);

// Same, with every leaf in one group (the max over leaves per cell, as the reference's
// splat): bounds ONE path per pair, not their sum. For measurements only (how much the
// sum over sub-domains costs in tightness); never used for tables.
std::vector<CellBound> bound_pair_max_only(const PairJob& job, const Vec3& light,
                                           const geometry::Receiver& receiver, int res,
                                           const BoundParams& params, PairStats* stats);

}  // namespace caustics::bounds

// SPDX-License-Identifier: Apache-2.0
// Harness of the two-bounce bound tests: finds ordered triangle pairs that carry paths
// (forward trace with a brute-force nearest hit), bounds them with bound_pair and checks
// seeded random forward-traced paths (tests/support/two_vertex_oracle.h) against the
// bounds: every admissible path needs an entry at its cell, and the entry must be >= its
// finite-difference irradiance E (up to the FD error estimate).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/bounds/bound_params.h"
#include "common/bounds/pair_bounder.h"
#include "common/geometry/mesh.h"
#include "tests/support/two_vertex_oracle.h"

namespace caustics::bounds::pair_test {

namespace ct = caustics::testing;

// Two triangle lists (vertex-1 side and vertex-2 side; the same mesh for TT through one
// object), the chain and the configuration.
struct PairCase {
    std::string label;
    geometry::Mesh first, second;
    bool same_mesh = true;  // skip t1 == t2 when searching pairs
    scene::Chain chain = scene::Chain::TT;
    // Light, receiver, events and indices of refraction (setup.first / second .tri are
    // filled per pair); res is the receiver grid.
    ct::TwoVertexSetup setup;
    int res = 128;
    // The bounder's receiver_one_sided (the oracle's receiver_two_sided is its negation).
    bool receiver_one_sided = false;
    BoundParams params;
    std::size_t pairs = 40;             // distinct path-carrying pairs to check
    std::size_t search_draws = 200000;  // photons drawn to find them
    std::size_t samples_per_pair = 2000;
    std::uint64_t seed = 1;
};

struct PairOutcome {
    std::size_t pairs = 0, admissible = 0, checked = 0, missing = 0, violations = 0;
    std::size_t on_unbounded = 0, bad_values = 0, unreliable = 0;
    double median = 0.0, p99 = 0.0;
    double max_only_median = 0.0;  // the same with bound_pair_max_only (one path per pair)
    std::vector<double> ratios;    // bound / E of the checks on finite bounds
    double bound_seconds = 0.0;    // CPU time of bound_pair summed over the pairs
    PairStats stats;
};

// A pair given directly (hard cases): checked the same way.
struct PairRef {
    int first = 0, second = 0;
};

// Finds path-carrying pairs of `c` (seeded).
std::vector<PairRef> find_pairs(const PairCase& c);

// One pair with its oracle setup (triangles filled) and its bounder job.
struct PairItem {
    ct::TwoVertexSetup setup;
    PairJob job;
    std::string name;
};

// Bounds every item (res x res grid), draws samples_per_item seeded uniform (u1, v1) on
// each T1, and checks every admissible path reaching the receiver: an entry at its cell,
// bound >= E - FD error. Prints one "[pairs]" line; adds a gtest failure per violation
// (missing entry, bound < E, NaN / negative / out-of-grid output).
PairOutcome check_items(const std::string& label, const std::vector<PairItem>& items, int res,
                        const BoundParams& params, std::size_t samples_per_item,
                        std::uint64_t seed);

// Bounds and checks `pairs` of `c` (check_items); prints one "[pairs]" line. Adds a gtest failure per
// violation (missing entry, bound < E, NaN / negative / out-of-grid output).
PairOutcome check_pairs(const PairCase& c, const std::vector<PairRef>& pairs);

}  // namespace caustics::bounds::pair_test

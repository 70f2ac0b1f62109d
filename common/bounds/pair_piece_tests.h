// SPDX-License-Identifier: Apache-2.0
// The per-pair cone tests of candidate_pairs (pair_candidates.h): the generalized
// half-vector test at both vertices for pieces of t1 and t2 (the half_vector and domain
// stages), with the receiver split into pieces a direction cone can hold.
#pragma once

#include <array>
#include <vector>

#include "common/bounds/pair_geometry.h"
#include "common/geometry/receiver.h"

namespace caustics::bounds::pair_detail {

// Everything the per-pair tests need that depends on the scene only.
struct Setup {
    VertexRule rule1, rule2;
    Vec3 light{0.0};
    geometry::Receiver receiver;
    std::array<Vec3, 4> receiver_corners{};
    double scale = 1.0;  // coordinate magnitude for the cones' validity
    int receiver_depth = 3;
    int domain_depth = 2;
    int second_domain_depth = 1;
};

// Per vertex-2 triangle: what the per-pair tests reuse.
struct Second {
    Corners corners;
    Range receiver_side;  // n2 . (x3 - x2)
    Cone normal;
    std::vector<Cone> receiver;  // receiver_cones
};

// Appends the cones of x3 - x2 (x2 in t2) over the receiver piece [u0, u0 + size] x
// [v0, v0 + size], split into 4 where the cone is too wide (invalid), down to `depth`
// more levels (an invalid cone is kept at the last level: it rules nothing out). They
// depend on t2 only, so they are built once per vertex-2 triangle.
void receiver_cones(const Setup& s, const Corners& t2, double u0, double v0, double size,
                    int depth, std::vector<Cone>& out);

// The generalized half-vector test (with cone side rules) at both vertices for x1 in the
// piece p of t1 and x2 in the piece q of t2 (normal2: q's normal cone; t2's receiver
// cones hold q's directions too). False: no admissible path through the pieces.
bool piece_possible(const Setup& s, const Corners& p, const Corners& q, const Cone& normal2,
                    const Second& t2);
// The same for the whole of t2.
bool piece_possible(const Setup& s, const Corners& p, const Second& t2);

// The domain stage: some sub-triangle of p (down to `depth` more levels), with some
// sub-triangle of t2 (down to s.second_domain_depth levels), is possible.
bool domain_possible(const Setup& s, const Corners& p, const Second& t2, int depth);

}  // namespace caustics::bounds::pair_detail

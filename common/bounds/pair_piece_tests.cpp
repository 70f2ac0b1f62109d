// SPDX-License-Identifier: Apache-2.0
// Per-pair cone tests of the pair pruning (pair_piece_tests.h).
#include "common/bounds/pair_piece_tests.h"

namespace caustics::bounds::pair_detail {

void receiver_cones(const Setup& s, const Corners& t2, double u0, double v0, double size,
                    int depth, std::vector<Cone>& out) {
    const auto r = receiver_piece(s.receiver.origin, s.receiver.edge_u, s.receiver.edge_v, u0,
                                  v0, size, size);
    std::array<Vec3, 12> w;
    for (std::size_t k = 0; k < 4; ++k)
        for (std::size_t j = 0; j < 3; ++j)
            w[3 * k + j] = r[k] - t2.p[j];
    const Cone next = cone_of(w, s.scale);
    if (next.valid || depth == 0) {
        out.push_back(next);
        return;
    }
    const double h = 0.5 * size;
    receiver_cones(s, t2, u0, v0, h, depth - 1, out);
    receiver_cones(s, t2, u0 + h, v0, h, depth - 1, out);
    receiver_cones(s, t2, u0, v0 + h, h, depth - 1, out);
    receiver_cones(s, t2, u0 + h, v0 + h, h, depth - 1, out);
}

// Vertex 1: cones of x_L - x1, x2 - x1 and n1; vertex 2: x1 - x2 (the negated cone),
// x3 - x2 per receiver piece and n2.
bool piece_possible(const Setup& s, const Corners& p, const Corners& q, const Cone& normal2,
                    const Second& t2) {
    std::array<Vec3, 3> to_light;
    std::array<Vec3, 9> to_t2;
    for (std::size_t i = 0; i < 3; ++i) {
        to_light[i] = s.light - p.p[i];
        for (std::size_t j = 0; j < 3; ++j)
            to_t2[3 * i + j] = q.p[j] - p.p[i];
    }
    const Cone prev1 = cone_of(to_light, s.scale), next1 = cone_of(to_t2, s.scale);
    const Cone normal1 = cone_of(p.n, 1.0);
    if (vertex_excluded(s.rule1, prev1, next1, normal1))
        return false;
    const Cone prev2{-next1.axis, next1.half, next1.valid};
    for (const Cone& next2 : t2.receiver)
        if (!vertex_excluded(s.rule2, prev2, next2, normal2))
            return true;
    return false;
}

bool piece_possible(const Setup& s, const Corners& p, const Second& t2) {
    return piece_possible(s, p, t2.corners, t2.normal, t2);
}

namespace {

// Some sub-triangle of q (down to `depth` more levels) is possible with the piece p.
bool second_domain_possible(const Setup& s, const Corners& p, const Corners& q,
                            const Second& t2, int depth) {
    if (depth == 0)
        return true;
    for (const Corners& child : split(q))
        if (piece_possible(s, p, child, cone_of(child.n, 1.0), t2) &&
            second_domain_possible(s, p, child, t2, depth - 1))
            return true;
    return false;
}

}  // namespace

bool domain_possible(const Setup& s, const Corners& p, const Second& t2, int depth) {
    if (depth == 0)
        return second_domain_possible(s, p, t2.corners, t2, s.second_domain_depth);
    for (const Corners& child : split(p))
        if (piece_possible(s, child, t2) && domain_possible(s, child, t2, depth - 1))
            return true;
    return false;
}

}  // namespace caustics::bounds::pair_detail

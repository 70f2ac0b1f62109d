// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/triangle_bounder.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include <glm/geometric.hpp>

#include "common/bounds/box_analysis.h"
#include "common/bounds/leaf_splat.h"
#include "common/math/interval.h"
#include "common/util/check.h"

namespace caustics::bounds {
namespace {

using Leaf = SplatLeaf;

struct Node {
    Box box;
    int depth = 0;
    long group = -1;  // certified ancestor's group, or -1
};

TriangleConstants triangle_constants(const SpecularTriangle& t, const Vec3& light,
                                     const geometry::Receiver& rc) {
    const Vec3 g = glm::cross(t.e1, t.e2);
    const double g_len = glm::length(g);
    TriangleConstants c;
    // h = |g . (p0 - pL)| / |g|, x_u = |g| / |eu x ev|; rounded up by a few ulps.
    c.plane_distance = std::fabs(glm::dot(g, t.p0 - light)) / g_len * (1.0 + 1e-14);
    c.area_ratio = g_len / glm::length(glm::cross(rc.edge_u, rc.edge_v)) * (1.0 + 1e-14);
    return c;
}

BoxPolynomials build(const TriangleJob& job, const Box& box, const Vec3& light,
                     const geometry::Receiver& rc, RefractionSide side) {
    if (job.chain == scene::Chain::R)
        return reflection_polynomials(job.triangle, box, light, rc);
    return refraction_polynomials(job.triangle, box, light, rc, job.ior, side);
}

// Runs one quadtree pass, appending leaves (group ids from *next_group).
void run_pass(const TriangleJob& job, const Vec3& light, const geometry::Receiver& rc,
              int res, const BoundParams& params, RefractionSide side,
              const TriangleConstants& tc, bool certify, long* next_group,
              std::vector<Leaf>* leaves, TriangleStats* st) {
    std::deque<Node> queue{Node{}};
    long nodes = 0;
    while (!queue.empty()) {
        Node node = queue.front();
        queue.pop_front();
        ++nodes;
        st->max_depth = std::max(st->max_depth, node.depth);
        const BoxPolynomials bp = build(job, node.box, light, rc, side);
        const bool try_certify = certify && node.group < 0;
        BoxVerdict v = analyze_box(bp, node.box, tc, params, try_certify);
        if (v.action == BoxAction::discard) {
            ++st->discarded;
            continue;
        }
        long group = node.group;
        if (v.flags.certified && group < 0) {
            group = (*next_group)++;
            ++st->certified_groups;
        }
        const bool capped = nodes + static_cast<long>(queue.size()) >=
                            params.max_nodes_per_triangle;
        const bool can_split = node.box.du > params.min_box && !capped;
        // Outside a certified sub-domain, split a bounded leaf until it certifies.
        if (v.action == BoxAction::leaf && certify && group < 0 &&
            !v.flags.irradiance_unbounded && can_split)
            v.action = BoxAction::split;
        if (v.action == BoxAction::split && can_split) {
            const double hu = node.box.du * 0.5, hv = node.box.dv * 0.5;
            const double u0 = node.box.u0, v0 = node.box.v0;
            for (int k = 0; k < 4; ++k) {
                const Box child{u0 + (k & 1 ? hu : 0.0), v0 + (k & 2 ? hv : 0.0), hu, hv};
                queue.push_back(Node{child, node.depth + 1, group});
            }
            continue;
        }
        if (v.action == BoxAction::split) {  // node cap reached: conservative leaf
            ++st->node_cap_hits;
            v.value = k_unbounded;
            if (v.flags.position_unresolved)
                v.u2 = v.v2 = math::Interval(0.0, 1.0);
        }
        if (certify && group < 0) {
            // No certificate: the number of paths to a point is unknown.
            ++st->uncertified_leaves;
            v.value = k_unbounded;
        }
        Leaf leaf;
        leaf.group = group >= 0 ? group : (*next_group)++;
        leaf.value = v.value;
        if (!cell_span(v.u2, res, &leaf.i0, &leaf.i1) ||
            !cell_span(v.v2, res, &leaf.j0, &leaf.j1))
            continue;
        ++st->leaves;
        st->unbounded_leaves += v.value >= k_unbounded;
        st->unresolved_leaves += v.flags.position_unresolved;
        leaves->push_back(leaf);
    }
    st->nodes += nodes;
}

std::vector<CellBound> bound_impl(const TriangleJob& job, const Vec3& light,
                                  const geometry::Receiver& rc, int res,
                                  const BoundParams& params, bool certify,
                                  TriangleStats* stats) {
    CAUSTICS_CHECK(res >= 1);
    TriangleStats local;
    TriangleStats* st = stats ? stats : &local;
    const TriangleConstants tc = triangle_constants(job.triangle, light, rc);
    std::vector<Leaf> leaves;
    // h = 0: the light lies in the triangle's plane, cos(theta1) = 0, no flux; a
    // degenerate triangle (no plane) carries none either.
    if (!(tc.plane_distance > 0.0) || !std::isfinite(tc.plane_distance) ||
        !(tc.area_ratio > 0.0) || !std::isfinite(tc.area_ratio))
        return {};
    // An identically zero shading-normal field defines no specular direction anywhere
    // (every path is inadmissible); its polynomials are zero up to rounding and would
    // never resolve, so the triangle is skipped outright.
    const SpecularTriangle& t = job.triangle;
    if (t.n0 == Vec3(0.0) && t.dn1 == Vec3(0.0) && t.dn2 == Vec3(0.0))
        return {};
    long next_group = 0;
    if (job.chain == scene::Chain::R) {
        run_pass(job, light, rc, res, params, RefractionSide::entering, tc, certify,
                 &next_group, &leaves, st);
    } else {
        CAUSTICS_CHECK(job.chain == scene::Chain::T);
        for (RefractionSide side : {RefractionSide::entering, RefractionSide::exiting})
            run_pass(job, light, rc, res, params, side, tc, certify, &next_group, &leaves,
                     st);
    }
    if (!certify)  // max-only: one group for the whole triangle
        for (Leaf& l : leaves)
            l.group = 0;
    return splat_leaves(leaves, res);
}

}  // namespace

TriangleStats& TriangleStats::operator+=(const TriangleStats& o) {
    nodes += o.nodes;
    leaves += o.leaves;
    discarded += o.discarded;
    unbounded_leaves += o.unbounded_leaves;
    unresolved_leaves += o.unresolved_leaves;
    certified_groups += o.certified_groups;
    uncertified_leaves += o.uncertified_leaves;
    node_cap_hits += o.node_cap_hits;
    max_depth = std::max(max_depth, o.max_depth);
    return *this;
}

std::vector<CellBound> bound_triangle(const TriangleJob& job, const Vec3& light,
                                      const geometry::Receiver& receiver, int res,
                                      const BoundParams& params, TriangleStats* stats) {
    return bound_impl(job, light, receiver, res, params, true, stats);
}

std::vector<CellBound> bound_triangle_max_only(const TriangleJob& job, const Vec3& light,
                                               const geometry::Receiver& receiver, int res,
                                               const BoundParams& params,
                                               TriangleStats* stats) {
    return bound_impl(job, light, receiver, res, params, false, stats);
}

}  // namespace caustics::bounds

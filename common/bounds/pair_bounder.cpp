// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/pair_bounder.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include <glm/geometric.hpp>

#include "common/bounds/pair_box.h"
#include "common/util/check.h"

namespace caustics::bounds {
namespace {

using pair_detail::PairBoxVerdict;
using pair_detail::PairConstants;
using pair_detail::PairSetup;
using pair_detail::VertexPass;

// Pending injectivity certificates (pair_box.h InjectivityTest): a split box's test is
// checked on every terminal box (leaf or discarded) of its subtree; it holds for the
// box iff none fails, since the terminal boxes partition it. Deeper than this many
// pending tests per chain, no new ones are opened.
constexpr int k_max_pending = 24;

struct Candidate {
    pair_detail::InjectivityTest test;
    long group = 0;
    bool failed_rectangle = false;  // the rectangle test failed on some terminal box
    bool failed_convex = false;     // the convex test failed on a box meeting T1
    bool failed() const { return failed_rectangle && failed_convex; }
};

struct Node {
    Box box;
    int depth = 0;
    long group = -1;                  // group of an ancestor certified on its own box, or -1
    int pending[k_max_pending] = {};  // candidate ids, outermost first
    int pending_count = 0;
};

struct PendingLeaf {
    SplatLeaf leaf;
    long group = -1;  // as Node::group (or the leaf's own certified box)
    int pending[k_max_pending] = {};
    int pending_count = 0;
};

bool is_refraction(scene::Chain chain, int vertex) {
    switch (chain) {
    case scene::Chain::RR: return false;
    case scene::Chain::RT: return vertex == 2;
    case scene::Chain::TR: return vertex == 1;
    case scene::Chain::TT: return true;
    default: break;
    }
    CAUSTICS_CHECK(false && "bound_pair needs a two-bounce chain (RR, RT, TR, TT)");
    return false;
}

// The orientations of one vertex: R one pass; T entering (m = n, eta = 1 / ior) and
// exiting (m = -n, eta = ior), whose admissible paths never coincide.
std::vector<VertexPass> passes_of(bool refract, double ior) {
    if (!refract)
        return {VertexPass{}};
    return {VertexPass{true, 1.0, 1.0 / ior}, VertexPass{true, -1.0, ior}};
}

bool degenerate(const SpecularTriangle& t) {
    const double g = glm::length(glm::cross(t.e1, t.e2));
    return !(g > 0.0) || !std::isfinite(g);
}

bool zero_normals(const SpecularTriangle& t) {
    return t.n0 == Vec3(0.0) && t.dn1 == Vec3(0.0) && t.dn2 == Vec3(0.0);
}

// True when no vertex of T1 is provably off T2's plane ((P - P20) . (E1 x E2) = 0 up to
// rounding for all three corners).
bool coplanar(const SpecularTriangle& t1, const SpecularTriangle& t2) {
    const Vec3 corners[3] = {t1.p0, t1.p0 + t1.e1, t1.p0 + t1.e2};
    for (const Vec3& p : corners) {
        using math::Interval;
        // Corner sums are rounded: enclose them, then the exact triple product.
        pair_detail::V3<Interval> q;
        Interval* qc[3] = {&q.x, &q.y, &q.z};
        for (int k = 0; k < 3; ++k) {
            const double err = 4e-16 * (std::fabs(t1.p0[k]) + std::fabs(t1.e1[k]) +
                                        std::fabs(t1.e2[k]) + std::fabs(t2.p0[k]));
            *qc[k] = Interval::from_value_and_error(p[k] - t2.p0[k], err);
        }
        const Interval s = pair_detail::triple_c(q, t2.e1, t2.e2);
        if (s.lower() > 0.0 || s.upper() < 0.0)
            return false;
    }
    return true;
}

bool covers_grid(const SplatLeaf& l, int res) {
    return l.i0 == 0 && l.j0 == 0 && l.i1 == res - 1 && l.j1 == res - 1;
}

// Levels of extra subdivision of a terminal box on which a pending test fails (the
// enclosure of a large discarded box is often too loose to pass).
constexpr int k_refine_levels = 2;

// Checks the pending tests of `node`'s ancestors on `box` (a terminal box or a piece of
// one) with Jacobian enclosure j; where the outermost test still alive fails, the box is
// split and its pieces checked instead, up to `levels` times.
void check_pending(const PairSetup& setup, const Box& box, const math::Taylor1 j[2][2],
                   bool whole_box, const Node& node, std::vector<Candidate>* candidates,
                   int levels) {
    const bool meets_triangle = box.u0 + box.v0 <= 1.0;
    bool outermost_fails = false, first_alive = true;
    bool fail_rect[k_max_pending] = {}, fail_conv[k_max_pending] = {};
    for (int k = 0; k < node.pending_count; ++k) {
        const Candidate& c = (*candidates)[static_cast<std::size_t>(node.pending[k])];
        if (c.failed())
            continue;
        fail_rect[k] =
            !c.failed_rectangle && (!whole_box || !pair_detail::passes_rectangle(c.test, j));
        fail_conv[k] = meets_triangle && !c.failed_convex &&
                       (!whole_box || !pair_detail::passes_convex(c.test, j));
        if (first_alive)
            outermost_fails = fail_rect[k] || fail_conv[k];
        first_alive = false;
    }
    if (outermost_fails && levels > 0) {
        const double hu = box.du * 0.5, hv = box.dv * 0.5;
        for (int q = 0; q < 4; ++q) {
            const Box piece{box.u0 + (q & 1 ? hu : 0.0), box.v0 + (q & 2 ? hv : 0.0), hu, hv};
            math::Taylor1 jp[2][2];
            const bool whole = pair_detail::jacobian_on_box(setup, piece, jp);
            check_pending(setup, piece, jp, whole, node, candidates, levels - 1);
        }
        return;
    }
    for (int k = 0; k < node.pending_count; ++k) {
        Candidate& c = (*candidates)[static_cast<std::size_t>(node.pending[k])];
        c.failed_rectangle = c.failed_rectangle || fail_rect[k];
        c.failed_convex = c.failed_convex || fail_conv[k];
    }
}

// Runs one pass (orientation of the T vertices), appending its leaves. Returns true when
// a leaf without a finite bound covers the whole grid: every cell's sum is then
// k_unbounded whatever the other leaves, so the pair's work stops there.
bool run_pass(const PairSetup& setup, int res, const BoundParams& params,
              const PairConstants& pc, bool certify, long* next_group,
              std::vector<SplatLeaf>* leaves, PairStats* st) {
    std::deque<Node> queue{Node{}};
    std::vector<Candidate> candidates;
    std::vector<PendingLeaf> pending_leaves;
    long nodes = 0;
    while (!queue.empty()) {
        const Node node = queue.front();
        queue.pop_front();
        ++nodes;
        st->max_depth = std::max(st->max_depth, node.depth);
        PairBoxVerdict v = pair_detail::analyze_pair_box(setup, node.box, pc, params,
                                                         certify && node.group < 0);
        long group = node.group;
        if (v.certified && group < 0)
            group = (*next_group)++;
        const bool capped =
            nodes + static_cast<long>(queue.size()) >= params.max_nodes_per_triangle;
        const bool can_split = node.box.du > params.min_box && !capped;
        // Outside a certified box, split a bounded leaf until it certifies.
        if (v.action == BoxAction::leaf && certify && group < 0 &&
            !v.flags.irradiance_unbounded && can_split)
            v.action = BoxAction::split;
        if (v.action == BoxAction::split && can_split) {
            Node child_template = node;
            child_template.depth = node.depth + 1;
            child_template.group = group;
            if (certify && group < 0 && node.pending_count < k_max_pending) {
                auto test = pair_detail::injectivity_test_of(v.jacobian);
                if (test.det_sign == 0)
                    test = pair_detail::injectivity_test_at_centre(setup, node.box);
                if (test.det_sign != 0) {
                    child_template.pending[child_template.pending_count++] =
                        static_cast<int>(candidates.size());
                    candidates.push_back(Candidate{test, (*next_group)++});
                }
            }
            const double hu = node.box.du * 0.5, hv = node.box.dv * 0.5;
            const double u0 = node.box.u0, v0 = node.box.v0;
            for (int k = 0; k < 4; ++k) {
                Node child = child_template;
                child.box = Box{u0 + (k & 1 ? hu : 0.0), v0 + (k & 2 ? hv : 0.0), hu, hv};
                queue.push_back(child);
            }
            continue;
        }
        // A terminal box: every pending test of its ancestors must hold on it.
        check_pending(setup, node.box, v.jacobian, v.jacobian_whole_box, node, &candidates,
                      k_refine_levels);
        if (v.action == BoxAction::discard) {
            ++st->discarded;
            continue;
        }
        if (v.action == BoxAction::split) {  // node cap reached: conservative leaf
            ++st->node_cap_hits;
            v.value = k_unbounded;
            if (v.flags.position_unresolved)
                v.u3 = v.v3 = math::Interval(0.0, 1.0);
        }
        PendingLeaf pl;
        pl.group = group;
        pl.pending_count = node.pending_count;
        std::copy(node.pending, node.pending + node.pending_count, pl.pending);
        pl.leaf.value = v.value;
        if (!cell_span(v.u3, res, &pl.leaf.i0, &pl.leaf.i1) ||
            !cell_span(v.v3, res, &pl.leaf.j0, &pl.leaf.j1))
            continue;
        ++st->leaves;
        st->unresolved_leaves += v.flags.position_unresolved;
        if (pl.leaf.value >= k_unbounded && covers_grid(pl.leaf, res)) {
            ++st->unbounded_leaves;
            st->nodes += nodes;
            return true;
        }
        pending_leaves.push_back(pl);
    }
    st->nodes += nodes;
    // Groups: the outermost box whose certificate held, else the leaf's own group;
    // none: the number of paths to a point is unknown (k_unbounded).
    std::vector<char> used(candidates.size(), 0);
    for (PendingLeaf& pl : pending_leaves) {
        long group = pl.group;
        for (int k = 0; k < pl.pending_count; ++k) {
            const auto id = static_cast<std::size_t>(pl.pending[k]);
            if (!candidates[id].failed()) {
                group = candidates[id].group;
                used[id] = 1;
                break;
            }
        }
        if (certify && group < 0) {
            ++st->uncertified_leaves;
            pl.leaf.value = k_unbounded;
        }
        pl.leaf.group = group >= 0 ? group : (*next_group)++;
        st->unbounded_leaves += pl.leaf.value >= k_unbounded;
        leaves->push_back(pl.leaf);
    }
    for (char u : used)
        st->certified_groups += u;
    return false;
}

}  // namespace

PairStats& PairStats::operator+=(const PairStats& o) {
    pairs += o.pairs;
    skipped += o.skipped;
    nodes += o.nodes;
    leaves += o.leaves;
    discarded += o.discarded;
    unbounded_leaves += o.unbounded_leaves;
    unresolved_leaves += o.unresolved_leaves;
    certified_groups += o.certified_groups;
    uncertified_leaves += o.uncertified_leaves;
    node_cap_hits += o.node_cap_hits;
    saturated += o.saturated;
    max_depth = std::max(max_depth, o.max_depth);
    return *this;
}

namespace {

std::vector<CellBound> bound_impl(const PairJob& job, const Vec3& light,
                                  const geometry::Receiver& receiver, int res,
                                  const BoundParams& params, bool max_only, PairStats* stats) {
    CAUSTICS_CHECK(res >= 1);
    PairStats local;
    PairStats* st = stats ? stats : &local;
    const bool refract1 = is_refraction(job.chain, 1);
    const bool refract2 = is_refraction(job.chain, 2);
    const SpecularTriangle& t1 = job.first;
    const Vec3 g1 = glm::cross(t1.e1, t1.e2);
    const double g1_len = glm::length(g1);
    PairConstants pc;
    // h = |g1 . (p0 - pL)| / |g1|, x_u = |g1| / |eu x ev|; rounded up by a few ulps.
    pc.plane_distance = std::fabs(glm::dot(g1, t1.p0 - light)) / g1_len * (1.0 + 1e-14);
    pc.area_ratio =
        g1_len / glm::length(glm::cross(receiver.edge_u, receiver.edge_v)) * (1.0 + 1e-14);
    if (degenerate(t1) || degenerate(job.second) || receiver.is_degenerate() ||
        !(pc.plane_distance > 0.0) || !std::isfinite(pc.plane_distance) ||
        !(pc.area_ratio > 0.0) || !std::isfinite(pc.area_ratio) || zero_normals(t1) ||
        zero_normals(job.second) || coplanar(t1, job.second)) {
        ++st->skipped;
        return {};
    }
    ++st->pairs;
    std::vector<SplatLeaf> leaves;
    long next_group = 0;
    PairSetup setup;
    setup.first = t1;
    setup.second = job.second;
    setup.light = light;
    setup.receiver = receiver;
    setup.receiver_one_sided = job.receiver_one_sided;
    for (const VertexPass& p1 : passes_of(refract1, job.ior1))
        for (const VertexPass& p2 : passes_of(refract2, job.ior2)) {
            setup.v1 = p1;
            setup.v2 = p2;
            if (run_pass(setup, res, params, pc, !max_only, &next_group, &leaves, st)) {
                ++st->saturated;
                std::vector<CellBound> all;
                all.reserve(static_cast<std::size_t>(res) * static_cast<std::size_t>(res));
                for (int j = 0; j < res; ++j)
                    for (int i = 0; i < res; ++i)
                        all.push_back(CellBound{i, j, k_unbounded});
                return all;
            }
        }
    if (max_only)
        for (SplatLeaf& l : leaves)
            l.group = 0;
    return splat_leaves(leaves, res);
}

}  // namespace

std::vector<CellBound> bound_pair(const PairJob& job, const Vec3& light,
                                  const geometry::Receiver& receiver, int res,
                                  const BoundParams& params, PairStats* stats) {
    return bound_impl(job, light, receiver, res, params, false, stats);
}

std::vector<CellBound> bound_pair_max_only(const PairJob& job, const Vec3& light,
                                           const geometry::Receiver& receiver, int res,
                                           const BoundParams& params, PairStats* stats) {
    return bound_impl(job, light, receiver, res, params, true, stats);
}

}  // namespace caustics::bounds

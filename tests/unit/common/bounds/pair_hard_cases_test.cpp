// SPDX-License-Identifier: Apache-2.0
// Hard cases of the two-bounce bounder (ALGORITHM-two-bounce §8), each a named test that
// checks the forward-traced paths against bound_pair (pair_check.h: no missing entry, no
// bound below the FD irradiance, no NaN / negative / off-grid output) plus the case's own
// property: grazing entry (bounds shrink with the light's height over T1's plane), total
// internal reflection at vertex 2 (all of it: no entry; part of it: covered), d1 nearly
// parallel to T2's plane (kappa2 -> 0), a caustic fold (no finite bound there, still
// >= truth), adjacent triangles sharing an edge (a prism), and pairs with no path at all
// (coplanar, self pair, light in T1's plane, degenerate T1): empty output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "tests/support/two_vertex_cases.h"
#include "tests/unit/common/bounds/pair_check.h"

namespace caustics::bounds::pair_test {
namespace {

// A flat-shaded oracle triangle with corners ordered so that its face normal points
// along `facing`.
ct::SpecularTriangle flat(Vec3 a, Vec3 b, Vec3 c, const Vec3& facing) {
    if (glm::dot(glm::cross(b - a, c - a), facing) < 0.0)
        std::swap(b, c);
    ct::SpecularTriangle t;
    t.p = {a, b, c};
    const Vec3 n = glm::normalize(glm::cross(b - a, c - a));
    t.n = {n, n, n};
    return t;
}

PairItem item(const std::string& name, scene::Chain chain, const ct::SpecularTriangle& t1,
              const ct::SpecularTriangle& t2, const Vec3& light, const geometry::Receiver& rc,
              double ior = 1.5) {
    PairItem it;
    it.name = name;
    it.setup.light = light;
    it.setup.receiver = rc;
    it.setup.receiver_two_sided = true;
    const bool r1 = chain == scene::Chain::RR || chain == scene::Chain::RT;
    const bool r2 = chain == scene::Chain::RR || chain == scene::Chain::TR;
    it.setup.first = {t1, r1 ? ct::SpecularEvent::reflection : ct::SpecularEvent::refraction,
                      ior};
    it.setup.second = {t2, r2 ? ct::SpecularEvent::reflection : ct::SpecularEvent::refraction,
                       ior};
    it.job.first = ct::to_solver(t1);
    it.job.second = ct::to_solver(t2);
    it.job.chain = chain;
    it.job.ior1 = it.job.ior2 = ior;
    return it;
}

BoundParams cheap() {
    BoundParams p;
    p.min_box = 1e-3;
    return p;
}

// Largest finite bound and the number of cells (NaN, negative and +inf never pass).
struct Summary {
    std::size_t cells = 0, unbounded = 0;
    double max_finite = 0.0;
    bool bad = false;
};
Summary summarize(const PairItem& it, int res, PairStats* st = nullptr) {
    Summary s;
    for (const CellBound& c :
         bound_pair(it.job, it.setup.light, it.setup.receiver, res, cheap(), st)) {
        ++s.cells;
        s.bad = s.bad || !(c.bound >= 0.0) || !(c.bound <= k_unbounded);
        if (c.bound >= k_unbounded)
            ++s.unbounded;
        else
            s.max_finite = std::max(s.max_finite, c.bound);
    }
    return s;
}

// A glass prism with its apex edge on the z axis: the left face (normal left-up) and
// the right face (normal right-up) share the edge; light from the left, receiver the
// plane x = 3 facing it.
const Vec3 k_apex0(0, 0, -1), k_apex1(0, 0, 1);
ct::SpecularTriangle prism_left() {
    return flat(k_apex0, k_apex1, Vec3(-1, -1.5, 0), Vec3(-3, 2, 0));
}
ct::SpecularTriangle prism_right() {
    return flat(k_apex0, k_apex1, Vec3(1, -1.5, 0), Vec3(3, 2, 0));
}
const geometry::Receiver k_wall{Vec3(3, -6, -6), Vec3(0, 0, 12), Vec3(0, 12, 0)};

TEST(PairHardCases, AdjacentTrianglesPrismTT) {
    const PairItem it = item("prism", scene::Chain::TT, prism_left(), prism_right(),
                             Vec3(-4, -2.5, 0.1), k_wall);
    const PairOutcome o = check_items("prism TT", {it}, 64, cheap(), 20000, 71);
    EXPECT_GE(o.checked, 5000u);
    EXPECT_GT(o.ratios.size(), 1000u) << "the prism's paths should have finite bounds";
}

TEST(PairHardCases, TotalInternalReflectionAtSecondVertex) {
    // ior 2.5: critical angle 23.6 deg, the 67 deg prism reflects every ray internally.
    const PairItem all = item("prism ior 2.5", scene::Chain::TT, prism_left(), prism_right(),
                              Vec3(-4, -2.5, 0.1), k_wall, 2.5);
    const PairOutcome o = check_items("prism TT ior 2.5", {all}, 64, cheap(), 20000, 72);
    EXPECT_EQ(o.admissible, 0u) << "the oracle finds paths: the case is not all-TIR";
    const Summary s = summarize(all, 64);
    EXPECT_FALSE(s.bad);
    EXPECT_EQ(s.cells, 0u) << "a pair that reflects everything internally needs no entry";
    // ior 1.65: the critical angle cuts T1 (boxes straddle cos^2 = 0 at vertex 2).
    const PairItem part = item("prism ior 1.65", scene::Chain::TT, prism_left(), prism_right(),
                               Vec3(-4, -2.5, 0.1), k_wall, 1.65);
    const PairOutcome p = check_items("prism TT ior 1.65", {part}, 64, cheap(), 20000, 73);
    EXPECT_GE(p.checked, 500u);
    EXPECT_LT(p.admissible, 19000u) << "expected part of T1 to be total internal reflection";
}

TEST(PairHardCases, GrazingEntryBoundsShrinkWithTheLightsHeight) {
    const ct::SpecularTriangle t1 = prism_left(), t2 = prism_right();
    const Vec3 n1 = glm::normalize(t1.geometric_normal());
    // In T1's plane, beyond the far corner, lifted by `height` along the normal.
    const Vec3 base = Vec3(-1, -1.5, 0) + 2.0 * (Vec3(-1, -1.5, 0) - Vec3(0, 0, 0));
    double max_finite[2] = {0.0, 0.0};
    const double heights[2] = {1e-2, 1e-4};
    for (int k = 0; k < 2; ++k) {
        const PairItem it =
            item("grazing", scene::Chain::TT, t1, t2, base + heights[k] * n1, k_wall);
        check_items("grazing entry TT", {it}, 64, cheap(), 20000, 74 + k);
        const Summary s = summarize(it, 64);
        EXPECT_FALSE(s.bad);
        max_finite[k] = s.max_finite;
    }
    std::printf("[pairs] grazing entry: max finite bound %.3g (height 1e-2), %.3g (1e-4)\n",
                max_finite[0], max_finite[1]);
    EXPECT_GT(max_finite[0], 0.0);
    EXPECT_LT(max_finite[1], 0.1 * max_finite[0]) << "E ~ cos(theta1) ~ height: bounds -> 0";
}

TEST(PairHardCases, RayNearlyParallelToSecondPlaneRR) {
    // T1: mirror y = 0 (normal +y); light (-3, 1, 0): rays leave along ~(3, 1, 0).
    const ct::SpecularTriangle t1 =
        flat(Vec3(-1, 0, -1), Vec3(1, 0, -1), Vec3(0, 0, 1.5), Vec3(0, 1, 0));
    // T2 tilted 5 deg off containing that direction (kappa2 small, grazing reflection).
    const Vec3 dir = glm::normalize(Vec3(3, 1, 0));
    const Vec3 side = glm::normalize(glm::cross(dir, Vec3(0, 0, 1)));  // down-right
    const double a = 5.0 * 3.14159265358979 / 180.0;
    const Vec3 n2 = glm::normalize(side * std::cos(a) - dir * std::sin(a));
    const Vec3 tangent = glm::normalize(glm::cross(Vec3(0, 0, 1), n2));
    const Vec3 c = Vec3(1.5, 0.5, 0) + 0.05 * side;
    const ct::SpecularTriangle t2 =
        flat(c - 1.5 * tangent - Vec3(0, 0, 1.5), c - 1.5 * tangent + Vec3(0, 0, 1.5),
             c + 1.5 * tangent, n2);
    const geometry::Receiver far_wall{Vec3(8, -8, -8), Vec3(0, 0, 16), Vec3(0, 16, 0)};
    const PairItem it = item("grazing RR", scene::Chain::RR, t1, t2, Vec3(-3, 1, 0), far_wall);
    const PairOutcome o = check_items("kappa2 -> 0 RR", {it}, 64, cheap(), 20000, 76);
    EXPECT_GE(o.checked, 1000u);
    EXPECT_FALSE(summarize(it, 64).bad);
}

TEST(PairHardCases, CausticFoldIsUnboundedAndCovered) {
    // T1: a big mirror at y = 5 facing down; the light below it, so the light's image is
    // far above; T2: a mirror in y = 0 whose corner normal at (1.2, 0, 0) is tilted
    // (spherical aberration); receiver y = 0.3 below the paraxial focus: the map folds.
    const ct::SpecularTriangle t1 =
        flat(Vec3(-3, 5, -3), Vec3(3, 5, -3), Vec3(0, 5, 4), Vec3(0, -1, 0));
    ct::SpecularTriangle t2 =
        flat(Vec3(0, 0, -1), Vec3(0, 0, 1), Vec3(1.2, 0, 0), Vec3(0, 1, 0));
    for (int k = 0; k < 3; ++k)
        if (t2.p[static_cast<std::size_t>(k)].x > 1.0)
            t2.n[static_cast<std::size_t>(k)] = glm::normalize(Vec3(-2, 1, 0));
    const geometry::Receiver plane{Vec3(-1, 0.3, 2), Vec3(0, 0, -4), Vec3(3, 0, 0)};
    const PairItem it = item("fold", scene::Chain::RR, t1, t2, Vec3(0.0, -25, 0.0), plane);
    const PairOutcome o = check_items("fold RR", {it}, 64, cheap(), 40000, 77);
    EXPECT_GE(o.checked, 1000u);
    PairStats st;
    const Summary s = summarize(it, 64, &st);
    EXPECT_FALSE(s.bad);
    EXPECT_GT(s.unbounded, 0u) << "det J = 0 inside T1: some cells can have no finite bound";
    EXPECT_GT(o.on_unbounded, 0u) << "some traced paths should land on the fold's cells";
}

// Every admissible preimage (u1, v1) of the receiver point (u3, v3): Newton on the
// oracle's extended map (central-difference Jacobian) from a grid of seeds, deduplicated.
std::vector<Vec2> preimages(const ct::TwoVertexSetup& s, double u3, double v3) {
    std::vector<Vec2> out;
    const int n = 24;
    for (int a = 0; a < n; ++a)
        for (int b = 0; a + b < n; ++b) {
            double u = (a + 0.3) / n, v = (b + 0.3) / n;
            for (int it = 0; it < 40; ++it) {
                const auto h = ct::extend_two_vertex(s, u, v);
                if (!h)
                    break;
                const double fu = h->u3 - u3, fv = h->v3 - v3;
                if (std::fabs(fu) + std::fabs(fv) < 1e-12)
                    break;
                const double e = 1e-7;
                const auto hu = ct::extend_two_vertex(s, u + e, v);
                const auto hv = ct::extend_two_vertex(s, u, v + e);
                if (!hu || !hv)
                    break;
                const double j00 = (hu->u3 - h->u3) / e, j01 = (hv->u3 - h->u3) / e;
                const double j10 = (hu->v3 - h->v3) / e, j11 = (hv->v3 - h->v3) / e;
                const double det = j00 * j11 - j01 * j10;
                if (!(std::fabs(det) > 0.0))
                    break;
                u -= (j11 * fu - j01 * fv) / det;
                v -= (-j10 * fu + j00 * fv) / det;
            }
            const auto p = ct::trace_two_vertex(s, u, v);
            if (!p || std::fabs(p->u3 - u3) + std::fabs(p->v3 - v3) > 1e-9)
                continue;
            bool seen = false;
            for (const Vec2& q : out)
                seen = seen || std::fabs(q.x - u) + std::fabs(q.y - v) < 1e-7;
            if (!seen)
                out.push_back(Vec2(u, v));
        }
    return out;
}

// Inside the fold's caustic a receiver point has two paths of the same pair: its cell
// needs an entry, and the bound must hold their SUM. (On this pair the bounder currently
// leaves every cell unbounded, so the sum is checked against k_unbounded only; a finite
// two-path case is a known gap of the tests, docs/BOUNDS.md.)
TEST(PairHardCases, FoldTwoPathPointsAreCovered) {
    const ct::SpecularTriangle t1 =
        flat(Vec3(-3, 5, -3), Vec3(3, 5, -3), Vec3(0, 5, 4), Vec3(0, -1, 0));
    ct::SpecularTriangle t2 =
        flat(Vec3(0, 0, -1), Vec3(0, 0, 1), Vec3(1.2, 0, 0), Vec3(0, 1, 0));
    for (int k = 0; k < 3; ++k)
        if (t2.p[static_cast<std::size_t>(k)].x > 1.0)
            t2.n[static_cast<std::size_t>(k)] = glm::normalize(Vec3(-2, 1, 0));
    const geometry::Receiver plane{Vec3(-1, 0.3, 2), Vec3(0, 0, -4), Vec3(3, 0, 0)};
    const PairItem it = item("fold", scene::Chain::RR, t1, t2, Vec3(0.0, -25, 0.0), plane);
    const int res = 64;
    std::unordered_map<long, double> cells;
    for (const CellBound& c : bound_pair(it.job, it.setup.light, plane, res, cheap(), nullptr))
        cells[static_cast<long>(c.j) * res + c.i] = c.bound;
    std::mt19937_64 rng(78);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    int doubles = 0, finite_doubles = 0, violations = 0;
    for (int k = 0; k < 4000 && doubles < 60; ++k) {
        double u = uni(rng), v = uni(rng);
        if (u + v > 1.0) {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        const auto h = ct::trace_two_vertex(it.setup, u, v);
        if (!h || !h->on_receiver)
            continue;
        const auto roots = preimages(it.setup, h->u3, h->v3);
        if (roots.size() < 2)
            continue;
        ++doubles;
        double sum = 0.0, err = 0.0;
        bool reliable = true;
        for (const Vec2& r : roots) {
            const auto e = ct::two_vertex_irradiance_fd(it.setup, r.x, r.y);
            reliable = reliable && e.reliable;
            sum += e.value;
            err += e.error;
        }
        const geometry::CellIndex cell = geometry::cell_of(Vec2(h->u3, h->v3), res);
        const auto found = cells.find(static_cast<long>(cell.j) * res + cell.i);
        ASSERT_NE(found, cells.end()) << "a two-path point's cell has no entry";
        if (!reliable)
            continue;
        finite_doubles += found->second < k_unbounded;
        if (sum - err > found->second) {
            ++violations;
            ADD_FAILURE() << "cell (" << cell.i << ", " << cell.j << "): " << roots.size()
                          << " paths, sum E = " << sum << " > bound " << found->second;
        }
    }
    std::printf(
        "[pairs] fold: %d receiver points with >= 2 paths, %d on finite bounds, %d "
        "violations\n",
        doubles, finite_doubles, violations);
    EXPECT_GE(doubles, 20) << "the fold should give receiver points with two paths";
}

TEST(PairHardCases, PairsWithoutPathsAreEmpty) {
    const geometry::Receiver floor{Vec3(-4, -2, -4), Vec3(8, 0, 0), Vec3(0, 0, 8)};
    const ct::SpecularTriangle a =
        flat(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0));
    const ct::SpecularTriangle b =
        flat(Vec3(1, 0, 0), Vec3(1, 0, 1), Vec3(0, 0, 1), Vec3(0, 1, 0));
    PairStats st;
    // Coplanar neighbours (one flat facet split in two) and a self pair.
    for (const auto& [t1, t2] : {std::pair{a, b}, std::pair{a, a}, std::pair{b, a}}) {
        for (scene::Chain chain : {scene::Chain::TT, scene::Chain::RR}) {
            const Summary s =
                summarize(item("flat", chain, t1, t2, Vec3(0.3, 2, 0.2), floor), 64, &st);
            EXPECT_EQ(s.cells, 0u);
            EXPECT_FALSE(s.bad);
        }
    }
    // The light in T1's plane (h = 0: no flux) and a zero-area T1.
    const Summary in_plane = summarize(item("h = 0", scene::Chain::TT, prism_left(),
                                            prism_right(), Vec3(-1, -1.5, 0) * 3.0, k_wall),
                                       64, &st);
    EXPECT_EQ(in_plane.cells, 0u);
    ct::SpecularTriangle zero = prism_left();
    zero.p[2] = 0.5 * (zero.p[0] + zero.p[1]);
    const Summary degenerate = summarize(
        item("zero area", scene::Chain::TT, zero, prism_right(), Vec3(-4, -2.5, 0.1), k_wall),
        64, &st);
    EXPECT_EQ(degenerate.cells, 0u);
    EXPECT_EQ(st.pairs, 0) << "every one of these pairs should be skipped outright";
    EXPECT_EQ(st.skipped, 8);
}

}  // namespace
}  // namespace caustics::bounds::pair_test

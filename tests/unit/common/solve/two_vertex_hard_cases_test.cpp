// SPDX-License-Identifier: Apache-2.0
// Hard cases of ALGORITHM-two-bounce §8 for the two-vertex map and solver, each checked
// against the ray-geometry oracle and for NaN / inf: grazing entry, TIR at vertex 2,
// kappa2 -> 0, adjacent triangles sharing an edge (prism), a pair on one plane, the
// receiver (or T2) behind a vertex, the light in T1's plane, self pairs and degenerate T2.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include "common/solve/two_vertex_solve.h"
#include "tests/support/two_vertex_cases.h"

namespace caustics::solve {
namespace {

namespace ct = caustics::testing;
using ct::SpecularEvent;

const SpecularEvent R = SpecularEvent::reflection;
const SpecularEvent T = SpecularEvent::refraction;

ct::SpecularTriangle flat(const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 n = glm::normalize(glm::cross(b - a, c - a));
    return {{a, b, c}, {n, n, n}};
}

bool finite3(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Every field of every returned path is finite (irradiance: finite and >= 0).
void expect_clean(const TwoVertexSolveResult& r, const char* what) {
    for (const TwoVertexPath& p : r.paths) {
        EXPECT_TRUE(std::isfinite(p.u1) && std::isfinite(p.v1) && std::isfinite(p.u2) &&
                    std::isfinite(p.v2))
            << what;
        EXPECT_TRUE(finite3(p.x1) && finite3(p.x2) && finite3(p.x3) && finite3(p.d0) &&
                    finite3(p.d1) && finite3(p.d2) && finite3(p.n1) && finite3(p.n2))
            << what;
        EXPECT_TRUE(std::isfinite(p.irradiance) && p.irradiance >= 0.0) << what;
    }
}

TwoVertexSolveResult solve(const ct::TwoVertexSetup& s, double u3, double v3) {
    return solve_two_vertex_paths(ct::to_solver(s.first), ct::to_solver(s.second), s.light,
                                  s.receiver, u3, v3);
}

// The oracle path through (u1, v1) must be found again, with the oracle's irradiance.
void expect_found(const ct::TwoVertexSetup& s, double u1, double v1, const char* what) {
    const auto hit = ct::extend_two_vertex(s, u1, v1);
    ASSERT_TRUE(hit && hit->admissible) << what;
    const TwoVertexSolveResult r = solve(s, hit->u3, hit->v3);
    expect_clean(r, what);
    bool found = false;
    for (const TwoVertexPath& p : r.paths) {
        if (std::max(std::fabs(p.u1 - u1), std::fabs(p.v1 - v1)) > 1e-7)
            continue;
        found = true;
        const ct::IrradianceEstimate e = ct::two_vertex_irradiance_fd(s, u1, v1);
        if (e.reliable) {
            EXPECT_NEAR(p.irradiance, e.value, 1e-4 * e.value + 2.0 * e.error) << what;
        }
    }
    EXPECT_TRUE(found) << what << " (" << u1 << ", " << v1 << "): " << r.paths.size()
                       << " paths, " << r.stats.boxes << " boxes";
}

// No path to any of a grid of receiver points; no NaN in the statistics' paths.
void expect_no_path(const ct::TwoVertexSetup& s, const char* what) {
    for (int i = 0; i <= 8; ++i)
        for (int j = 0; j <= 8; ++j) {
            const TwoVertexSolveResult r = solve(s, i / 8.0, j / 8.0);
            EXPECT_TRUE(r.paths.empty()) << what << " target " << i << "," << j;
            expect_clean(r, what);
        }
}

// A horizontal glass slab face y = 0 (T1, normal +y) and its parallel bottom y = -0.3
// (T2, normal -y, outward); the light just above T1's plane far to the left: entry at
// 89.4 deg, exit grazing too. Paths exist; E is finite, > 0 and equals the oracle's FD.
TEST(TwoVertexHardCases, GrazingEntry) {
    ct::TwoVertexSetup s;
    s.first = {flat(Vec3(-0.5, 0, -0.5), Vec3(-0.5, 0, 0.5), Vec3(0.5, 0, -0.5)), T, 1.5};
    s.second = {flat(Vec3(-0.3, -0.3, -0.6), Vec3(0.9, -0.3, -0.6), Vec3(-0.3, -0.3, 0.6)), T,
                1.5};
    ASSERT_GT(s.first.tri.n[0].y, 0.0);
    ASSERT_LT(s.second.tri.n[0].y, 0.0);
    s.light = Vec3(-50.0, 0.5, 0.0);
    s.receiver = {Vec3(3, -3, -3), Vec3(0, 0, 6), Vec3(0, 6, 0)};  // x = 3, facing -x
    int found = 0;
    for (double u : {0.1, 0.3, 0.5})
        for (double v : {0.1, 0.3}) {
            const auto hit = ct::extend_two_vertex(s, u, v);
            if (!hit || !hit->admissible)
                continue;
            ++found;
            expect_found(s, u, v, "grazing entry");
            const TwoVertexPoint p = evaluate_two_vertex(
                ct::to_solver(s.first), ct::to_solver(s.second), s.light, s.receiver, u, v);
            EXPECT_GT(p.irradiance, 0.0);
            EXPECT_TRUE(std::isfinite(p.irradiance));
        }
    EXPECT_GE(found, 3);
}

// Light from above through the top face, then a face tilted by 60 deg inside: incidence
// 60 deg > asin(1 / 1.5) everywhere, so TIR at vertex 2: the oracle has no trace, the
// box image of the leaving branch is empty, and the solver returns nothing.
TEST(TwoVertexHardCases, TotalInternalReflectionAtVertex2) {
    ct::TwoVertexSetup s;
    s.first = {flat(Vec3(-0.4, 0, -0.4), Vec3(-0.4, 0, 0.4), Vec3(0.4, 0, -0.4)), T, 1.5};
    const double c = std::cos((std::numbers::pi / 3.0)),
                 sn = std::sin((std::numbers::pi / 3.0));
    // T2's outward normal (sin 60, -cos 60, 0): the plane through (0, -0.5, 0).
    const Vec3 o(0.0, -0.5, 0.0), a(c, sn, 0.0), b(0.0, 0.0, 1.0);
    s.second = {flat(o - a - b, o + a - b, o - a + b), T, 1.5};
    if (glm::dot(s.second.tri.n[0], Vec3(sn, -c, 0.0)) < 0.0)
        std::swap(s.second.tri.p[1], s.second.tri.p[2]);
    s.second.tri = flat(s.second.tri.p[0], s.second.tri.p[1], s.second.tri.p[2]);
    s.light = Vec3(0.05, 5.0, 0.02);
    s.receiver = {Vec3(-4, -4, -4), Vec3(0, 0, 8), Vec3(8, 0, 0)};  // y = -4, facing +y
    int undefined = 0;
    for (double u : {0.1, 0.4, 0.7})
        for (double v : {0.1, 0.2})
            undefined += ct::extend_two_vertex(s, u, v) ? 0 : 1;
    EXPECT_EQ(undefined, 6);  // TIR at every sampled point: the case is what it claims
    const ChainVertex f = ct::to_solver(s.first), g = ct::to_solver(s.second);
    const TwoVertexBoxImage m =
        evaluate_two_vertex_box(f, g, s.light, s.receiver, bounds::Box{}, {true, false});
    EXPECT_TRUE(m.empty);
    expect_no_path(s, "TIR at vertex 2");
}

// R then R with T2's plane at 0.05 and 0.5 deg to the reflected ray (kappa2 ~ 0 near the
// path, exactly 0 on a curve of T1's square beside it): the grazing path is found with
// the oracle's irradiance, nothing is NaN.
TEST(TwoVertexHardCases, Kappa2NearZero) {
    ct::TwoVertexSetup s;
    s.first = {flat(Vec3(-0.2, 0, -0.2), Vec3(-0.2, 0, 0.2), Vec3(0.2, 0, -0.2)), R, 1.5};
    s.light = Vec3(-2.0, 2.0, 0.0);
    s.receiver = {Vec3(0, 4, -3), Vec3(6, 0, 0), Vec3(0, 0, 6)};  // y = 4, facing -y
    // The reflected ray of (u1, v1) by the one-bounce oracle; T2 centred on it.
    const double u1 = 0.3, v1 = 0.3;
    ct::OracleSetup one;
    one.light = s.light;
    one.receiver = s.receiver;
    const auto h1 = ct::extend_one_bounce(s.first.tri, u1, v1, one);
    ASSERT_TRUE(h1.has_value());
    const Vec3 d1 = h1->outgoing;
    for (double deg : {0.05, 0.5}) {
        const double eps = deg * std::numbers::pi / 180.0;
        const Vec3 side = glm::normalize(glm::cross(d1, Vec3(0, 0, 1)));  // in the xy plane
        const Vec3 face =
            glm::normalize(std::cos(eps) * (glm::dot(side, Vec3(-1, 1, 0)) > 0 ? side : -side) -
                           std::sin(eps) * d1);
        const Vec3 c2 = h1->x1 + 1.0 * d1;
        const Vec3 a = glm::normalize(glm::cross(face, Vec3(0, 0, 1)));
        const Vec3 b = glm::cross(face, a);
        s.second = {flat(c2 - 0.3 * a - 0.3 * b, c2 + 0.3 * a - 0.3 * b, c2 + 0.3 * b), R, 1.5};
        if (glm::dot(s.second.tri.n[0], face) < 0.0) {
            std::swap(s.second.tri.p[1], s.second.tri.p[2]);
            s.second.tri = flat(s.second.tri.p[0], s.second.tri.p[1], s.second.tri.p[2]);
        }
        const ChainVertex f = ct::to_solver(s.first), g = ct::to_solver(s.second);
        const TwoVertexPoint p = evaluate_two_vertex(f, g, s.light, s.receiver, u1, v1);
        ASSERT_TRUE(p.defined);
        EXPECT_LT(std::fabs(glm::dot(p.d1, p.n2)), 0.01);  // grazing: kappa2 ~ 0 here
        expect_found(s, u1, v1, "kappa2 ~ 0");
        for (int i = 0; i <= 4; ++i)
            expect_clean(solve(s, i / 4.0, 0.5), "kappa2 ~ 0, other targets");
        const TwoVertexBoxImage m =
            evaluate_two_vertex_box(f, g, s.light, s.receiver, bounds::Box{}, {});
        EXPECT_FALSE(std::isnan(m.u2.lower()) || std::isnan(m.u2.upper()));
    }
}

// A glass prism: two faces sharing the apex edge at 60 deg. Light enters the left face
// and leaves through the right one, also at points within 1e-3 of the shared edge.
TEST(TwoVertexHardCases, AdjacentTrianglesSharingAnEdge) {
    const Vec3 p(0, 1, -1), q(0, 1, 1), left(-0.577, 0, 0), right(0.577, 0, 0);
    ct::TwoVertexSetup s;
    s.first = {flat(q, p, left), T, 1.5};
    s.second = {flat(p, q, right), T, 1.5};
    // Outward normals: the left face's towards -x, the right face's towards +x.
    ASSERT_LT(s.first.tri.n[0].x, 0.0);
    ASSERT_GT(s.second.tri.n[0].x, 0.0);
    s.light = Vec3(-3.0, 0.6, 0.1);
    s.receiver = {Vec3(3, -4, -4), Vec3(0, 0, 8), Vec3(0, 8, 0)};  // x = 3, facing -x
    int found = 0;
    // Corner order (q, p, left): the shared edge is v = 0.
    for (double v : {1e-3, 1e-2, 0.1, 0.3})
        for (double u : {0.2, 0.5}) {
            const auto hit = ct::extend_two_vertex(s, u, v);
            if (!hit || !hit->admissible)
                continue;
            ++found;
            expect_found(s, u, v, "prism");
        }
    EXPECT_GE(found, 4);
}

// Two adjacent triangles on one plane: a ray leaving T1 never meets T2's plane ahead
// (tau1 = 0), so there is no TT (or RR) path to any receiver point.
TEST(TwoVertexHardCases, PairOnOnePlaneHasNoPath) {
    for (SpecularEvent e : {T, R}) {
        ct::TwoVertexSetup s;
        s.first = {flat(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0)), e, 1.5};
        s.second = {flat(Vec3(1, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 1)), e, 1.5};
        s.light = Vec3(0.3, 2.0, 0.4);
        s.receiver = {Vec3(-3, -2, -3), Vec3(0, 0, 6), Vec3(6, 0, 0)};
        for (double u : {0.2, 0.5})
            EXPECT_FALSE(ct::trace_two_vertex(s, u, 0.2).has_value());
        expect_no_path(s, e == T ? "coplanar TT" : "coplanar RR");
    }
}

// The receiver behind x2 (tau2 < 0), and T2 behind x1 (tau1 < 0): the backward
// extensions of real rays hit the target, but no path is admissible.
TEST(TwoVertexHardCases, ReceiverOrSecondTriangleBehindAVertex) {
    std::mt19937_64 rng(8);
    int checked = 0;
    for (ct::TwoChain c : {ct::TwoChain::RR, ct::TwoChain::TT, ct::TwoChain::RT}) {
        ct::TwoVertexSetup s;
        double u1 = 0, v1 = 0;
        while (!ct::random_two_vertex_setup(rng, c, 1.5, s, u1, v1)) {
        }
        const auto hit = ct::extend_two_vertex(s, u1, v1);
        // Receiver through x2 - d2 facing the ray's continuation backwards.
        ct::TwoVertexSetup behind = s;
        const Vec3 back = hit->x2 - 1.0 * hit->d2;
        behind.receiver.origin = back - 0.5 * s.receiver.edge_u - 0.5 * s.receiver.edge_v;
        const auto bh = ct::extend_two_vertex(behind, u1, v1);
        ASSERT_TRUE(bh.has_value());
        EXPECT_LT(bh->tau2, 0.0);  // the target is on the backward extension
        const TwoVertexSolveResult r = solve(behind, bh->u3, bh->v3);
        EXPECT_TRUE(r.paths.empty()) << ct::two_chain_name(c);
        expect_clean(r, "receiver behind x2");
        // T2 mirrored to behind x1.
        ct::TwoVertexSetup t2_behind = s;
        for (Vec3& pt : t2_behind.second.tri.p)
            pt = hit->x1 - (pt - hit->x1);
        const auto th = ct::extend_two_vertex(t2_behind, u1, v1);
        if (th) {
            EXPECT_FALSE(th->admissible);
        }
        for (int i = 0; i <= 4; ++i) {
            const TwoVertexSolveResult r2 = solve(t2_behind, i / 4.0, 0.5);
            for (const TwoVertexPath& p : r2.paths) {
                const auto o = ct::extend_two_vertex(t2_behind, p.u1, p.v1);
                EXPECT_TRUE(o && o->tau1 > 0.0 && o->admissible);
            }
            expect_clean(r2, "T2 behind x1");
        }
        ++checked;
    }
    EXPECT_EQ(checked, 3);
}

// The light exactly in T1's plane (h = 0): with flat normals no R or T path at all; with
// shading normals tilted towards the light a T path exists and carries E = 0 exactly;
// R stays inadmissible (the geometric side is 0).
TEST(TwoVertexHardCases, LightInFirstTrianglePlane) {
    for (SpecularEvent e : {R, T}) {
        ct::TwoVertexSetup s;
        s.first = {flat(Vec3(-0.3, 0, -0.3), Vec3(-0.3, 0, 0.3), Vec3(0.3, 0, -0.3)), e, 1.5};
        s.second = {flat(Vec3(-0.5, -0.4, -0.5), Vec3(1.5, -0.4, -0.5), Vec3(-0.5, -0.4, 1.5)),
                    T, 1.5};
        s.light = Vec3(-3.0, 0.0, 0.05);
        s.receiver = {Vec3(-4, -3, -4), Vec3(0, 0, 8), Vec3(8, 0, 0)};
        expect_no_path(s, "light in T1's plane, flat normals");
        // Normals tilted 30 deg towards the light: n . d0 < 0, the light still in the plane;
        // T2's shading normal along the refracted ray (exit without TIR).
        const Vec3 n = glm::normalize(Vec3(-0.5, 0.866, 0.0));
        s.first.tri.n = {n, n, n};
        const Vec3 m = glm::normalize(Vec3(0.908, -0.418, 0.0));
        s.second.tri.n = {m, m, m};
        int found = 0;
        for (double u : {0.2, 0.5})
            for (double v : {0.1, 0.3}) {
                const auto hit = ct::extend_two_vertex(s, u, v);
                if (e == R) {
                    EXPECT_FALSE(hit && hit->admissible);
                    continue;
                }
                if (!hit || !hit->admissible)
                    continue;
                ++found;
                const TwoVertexSolveResult r = solve(s, hit->u3, hit->v3);
                expect_clean(r, "light in T1's plane, tilted normals");
                ASSERT_FALSE(r.paths.empty());
                for (const TwoVertexPath& p : r.paths)
                    EXPECT_EQ(p.irradiance, 0.0);
            }
        if (e == T)
            EXPECT_GE(found, 2);
        else
            expect_no_path(s, "light in T1's plane, R, tilted normals");
    }
}

// T1 == T2 (the same triangle) and a zero-area T2: no path, no NaN.
TEST(TwoVertexHardCases, SelfPairAndDegenerateTriangle) {
    std::mt19937_64 rng(5);
    ct::TwoVertexSetup s;
    double u1 = 0, v1 = 0;
    while (!ct::random_two_vertex_setup(rng, ct::TwoChain::RR, 1.5, s, u1, v1)) {
    }
    ct::TwoVertexSetup self = s;
    self.second.tri = self.first.tri;
    expect_no_path(self, "T1 == T2");
    ct::TwoVertexSetup zero = s;
    zero.second.tri.p[2] = 0.5 * (zero.second.tri.p[0] + zero.second.tri.p[1]);
    expect_no_path(zero, "zero-area T2");
    const TwoVertexPoint p =
        evaluate_two_vertex(ct::to_solver(zero.first), ct::to_solver(zero.second), zero.light,
                            zero.receiver, u1, v1);
    EXPECT_FALSE(p.defined);
    EXPECT_FALSE(std::isnan(p.irradiance));
}

}  // namespace
}  // namespace caustics::solve

// SPDX-License-Identifier: Apache-2.0
// The two-vertex map (two_vertex_map.h) against the independent ray-geometry oracle
// (tests/support/two_vertex_oracle.h): values, admissibility, derivatives and irradiance
// versus differences, interval images enclosing point evaluations, no NaN / inf escaping.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "common/solve/two_vertex_map.h"
#include "tests/support/two_vertex_cases.h"

namespace caustics::solve {
namespace {

namespace ct = caustics::testing;
using math::Interval;

constexpr ct::TwoChain k_chains[] = {ct::TwoChain::RR, ct::TwoChain::RT, ct::TwoChain::TR,
                                     ct::TwoChain::TT};
constexpr double k_iors[] = {1.33, 1.5, 2.4};

bool no_nan(const Interval& x) { return !std::isnan(x.lower()) && !std::isnan(x.upper()); }

bool finite_point(const TwoVertexPoint& p) {
    const double v[] = {p.u2,     p.v2,     p.u3,  p.v3,   p.du3[0], p.du3[1],
                        p.dv3[0], p.dv3[1], p.det, p.tau1, p.tau2,   p.r};
    const Vec3 w[] = {p.x1, p.x2, p.x3, p.d0, p.d1, p.d2, p.n1, p.n2};
    return std::all_of(std::begin(v), std::end(v), [](double x) { return std::isfinite(x); }) &&
           std::all_of(std::begin(w), std::end(w),
                       [](const Vec3& x) {
                           return std::isfinite(x.x) && std::isfinite(x.y) &&
                                  std::isfinite(x.z);
                       }) &&
           !std::isnan(p.irradiance);
}

struct Draw {
    ct::TwoVertexSetup setup;
    ChainVertex first, second;
    double u1 = 0, v1 = 0;
};

Draw draw(std::mt19937_64& rng, ct::TwoChain c, double ior) {
    Draw d;
    while (!ct::random_two_vertex_setup(rng, c, ior, d.setup, d.u1, d.v1)) {
    }
    d.first = ct::to_solver(d.setup.first);
    d.second = ct::to_solver(d.setup.second);
    return d;
}

// Map and oracle agree on definedness, values and admissibility at the construction
// point (admissible by construction) and at random points of T1's square (mostly not).
TEST(TwoVertexMap, MatchesOracleOnRandomConfigurations) {
    std::mt19937_64 rng(20261221);
    std::uniform_real_distribution<double> uni(-0.2, 1.2);
    int compared = 0, admissible = 0, defined_mismatch = 0, flag_mismatch = 0;
    double worst = 0.0;
    for (ct::TwoChain c : k_chains)
        for (double ior : k_iors)
            for (int cfg = 0; cfg < 150; ++cfg) {
                const Draw d = draw(rng, c, ior);
                for (int k = 0; k < 8; ++k) {
                    const double u = k == 0 ? d.u1 : uni(rng), v = k == 0 ? d.v1 : uni(rng);
                    const auto o = ct::extend_two_vertex(d.setup, u, v);
                    const TwoVertexPoint p = evaluate_two_vertex(
                        d.first, d.second, d.setup.light, d.setup.receiver, u, v);
                    if (o.has_value() != p.defined) {
                        ++defined_mismatch;
                        continue;
                    }
                    if (!o)
                        continue;
                    ASSERT_TRUE(finite_point(p));
                    ++compared;
                    const double scale = 1.0 + std::max({std::fabs(o->u2), std::fabs(o->v2),
                                                         std::fabs(o->u3), std::fabs(o->v3)});
                    const double err =
                        std::max({std::fabs(o->u2 - p.u2), std::fabs(o->v2 - p.v2),
                                  std::fabs(o->u3 - p.u3), std::fabs(o->v3 - p.v3)}) /
                        scale;
                    worst = std::max(worst, err);
                    EXPECT_LE(glm::length(o->x3 - p.x3), 1e-9 * (1.0 + glm::length(o->x3)));
                    // (entering is only meaningful at T vertices.)
                    const bool t1 = c == ct::TwoChain::TR || c == ct::TwoChain::TT;
                    const bool t2 = c == ct::TwoChain::RT || c == ct::TwoChain::TT;
                    if (o->admissible != p.admissible || o->sides_ok != p.sides_ok ||
                        (t1 && o->entering1 != p.entering1) ||
                        (t2 && o->entering2 != p.entering2) || o->on_receiver != p.on_receiver)
                        ++flag_mismatch;
                    admissible += p.admissible ? 1 : 0;
                    if (k == 0) {
                        EXPECT_TRUE(p.admissible) << ct::two_chain_name(c) << " cfg " << cfg;
                    }
                }
            }
    EXPECT_LE(worst, 1e-9);
    EXPECT_EQ(defined_mismatch, 0);
    EXPECT_EQ(flag_mismatch, 0);
    EXPECT_GE(admissible, 1800);
    EXPECT_GE(compared, 6000);
    std::printf("compared %d points (%d admissible), worst relative error %.3g\n", compared,
                admissible, worst);
}

// du3, dv3 (dual numbers) versus central differences of the oracle; the irradiance versus
// the oracle's finite-difference E where that is reliable.
TEST(TwoVertexMap, DerivativesAndIrradianceMatchFiniteDifferences) {
    std::mt19937_64 rng(977);
    int checked = 0, irr_checked = 0;
    double worst_d = 0.0, worst_e = 0.0;
    for (ct::TwoChain c : k_chains)
        for (double ior : k_iors)
            for (int cfg = 0; cfg < 120; ++cfg) {
                const Draw d = draw(rng, c, ior);
                const TwoVertexPoint p = evaluate_two_vertex(d.first, d.second, d.setup.light,
                                                             d.setup.receiver, d.u1, d.v1);
                ASSERT_TRUE(p.admissible);
                const double h = 1e-6;
                const auto up = ct::extend_two_vertex(d.setup, d.u1 + h, d.v1);
                const auto um = ct::extend_two_vertex(d.setup, d.u1 - h, d.v1);
                const auto vp = ct::extend_two_vertex(d.setup, d.u1, d.v1 + h);
                const auto vm = ct::extend_two_vertex(d.setup, d.u1, d.v1 - h);
                if (up && um && vp && vm) {
                    const double fd[4] = {
                        (up->u3 - um->u3) / (2 * h), (vp->u3 - vm->u3) / (2 * h),
                        (up->v3 - um->v3) / (2 * h), (vp->v3 - vm->v3) / (2 * h)};
                    const double ad[4] = {p.du3[0], p.du3[1], p.dv3[0], p.dv3[1]};
                    const double scale = 1.0 + std::max({std::fabs(fd[0]), std::fabs(fd[1]),
                                                         std::fabs(fd[2]), std::fabs(fd[3])});
                    for (int k = 0; k < 4; ++k)
                        worst_d = std::max(worst_d, std::fabs(fd[k] - ad[k]) / scale);
                    ++checked;
                }
                const ct::IrradianceEstimate e =
                    ct::two_vertex_irradiance_fd(d.setup, d.u1, d.v1);
                if (e.reliable) {
                    ++irr_checked;
                    worst_e = std::max(worst_e,
                                       std::fabs(e.value - p.irradiance) / (e.value + e.error));
                    EXPECT_NEAR(p.irradiance, e.value, 1e-4 * e.value + 2.0 * e.error)
                        << ct::two_chain_name(c) << " ior " << ior << " cfg " << cfg;
                }
            }
    EXPECT_LE(worst_d, 1e-5);
    EXPECT_GE(checked, 1300);
    EXPECT_GE(irr_checked, 1000);
    std::printf("derivatives: %d checked, worst %.3g; irradiance: %d checked, worst rel %.3g\n",
                checked, worst_d, irr_checked, worst_e);
}

// Every point evaluation on a branch lies in the interval image of any box holding it;
// boxes proven empty hold no admissible point of the branch; no NaN endpoint.
TEST(TwoVertexMap, BoxImageEnclosesPointEvaluations) {
    std::mt19937_64 rng(4242);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    long checked = 0, empty_boxes = 0, in_empty_admissible = 0, outside = 0;
    for (ct::TwoChain c : k_chains)
        for (double ior : k_iors)
            for (int cfg = 0; cfg < 60; ++cfg) {
                const Draw d = draw(rng, c, ior);
                const TwoVertexBranches branches = two_vertex_branches(d.first, d.second);
                for (int b = 0; b < 6; ++b) {
                    const double side = std::ldexp(1.0, -static_cast<int>(uni(rng) * 9.0));
                    // Boxes around the construction point (so admissible points occur) or
                    // anywhere in the square.
                    const double cu = b % 2 ? d.u1 : uni(rng), cv = b % 2 ? d.v1 : uni(rng);
                    const bounds::Box box{cu - side * uni(rng), cv - side * uni(rng), side,
                                          side};
                    for (std::size_t k = 0; k < branches.count; ++k) {
                        const TwoVertexBranch br = branches.items[k];
                        const TwoVertexBoxImage m = evaluate_two_vertex_box(
                            d.first, d.second, d.setup.light, d.setup.receiver, box, br);
                        const TwoVertexBoxImage mv = evaluate_two_vertex_box_values(
                            d.first, d.second, d.setup.light, d.setup.receiver, box, br);
                        const Interval all[] = {
                            m.u2,     m.v2,     m.w2,     m.u3,     m.v3,   m.du3[0], m.du3[1],
                            m.dv3[0], m.dv3[1], m.det,    m.light1, m.geo1, m.tau1,   m.in2,
                            m.geo2,   m.tau2,   m.facing, mv.u3,    mv.v3,  mv.tau2};
                        for (const Interval& x : all)
                            ASSERT_TRUE(no_nan(x));
                        empty_boxes += m.empty ? 1 : 0;
                        for (int s = 0; s < 12; ++s) {
                            const double u = box.u0 + uni(rng) * box.du;
                            const double v = box.v0 + uni(rng) * box.dv;
                            const TwoVertexPoint p = evaluate_two_vertex_on(
                                d.first, d.second, d.setup.light, d.setup.receiver, u, v, br);
                            if (!p.defined)
                                continue;
                            if (p.admissible && (m.empty || mv.empty))
                                ++in_empty_admissible;
                            if (m.empty)
                                continue;
                            ++checked;
                            const double pv[] = {p.u2,     p.v2,     p.u3,     p.v3,
                                                 p.du3[0], p.du3[1], p.dv3[0], p.dv3[1]};
                            const Interval iv[] = {m.u2,     m.v2,     m.u3,     m.v3,
                                                   m.du3[0], m.du3[1], m.dv3[0], m.dv3[1]};
                            for (int q = 0; q < 8; ++q)
                                outside += iv[q].contains(pv[q]) ? 0 : 1;
                            outside +=
                                m.w2.contains(1.0 - p.u2 - p.v2) ||
                                        std::fabs(1.0 - p.u2 - p.v2 - m.w2.lower()) < 1e-12
                                    ? 0
                                    : 1;
                            outside += m.det.contains(p.det) ? 0 : 1;
                            outside += mv.u3.contains(p.u3) && mv.v3.contains(p.v3) ? 0 : 1;
                            // Sign quantities (positive multiples of geometric ones): the
                            // image must allow the point's sign.
                            auto sign_ok = [](const Interval& x, double value) {
                                return value > 0.0   ? x.upper() > 0.0
                                       : value < 0.0 ? x.lower() < 0.0
                                                     : x.contains(0.0);
                            };
                            const bounds::SpecularTriangle& t1 = d.first.tri;
                            const Vec3 n1 = t1.n0 + u * t1.dn1 + v * t1.dn2;
                            const double l1 = glm::dot(n1, d.setup.light - p.x1);
                            const double s1 =
                                d.first.event == Event::refraction && !br.entering1 ? -l1 : l1;
                            const double facing =
                                -glm::dot(p.d2, d.setup.receiver.scaled_normal());
                            const bool signs =
                                sign_ok(m.light1, s1) && sign_ok(m.tau1, p.tau1) &&
                                sign_ok(m.tau2, p.tau2) && sign_ok(m.facing, facing) &&
                                sign_ok(mv.tau1, p.tau1) && sign_ok(mv.facing, facing);
                            outside += signs ? 0 : 1;
                        }
                    }
                }
            }
    EXPECT_EQ(outside, 0);
    EXPECT_EQ(in_empty_admissible, 0);
    EXPECT_GE(checked, 20000);
    EXPECT_GE(empty_boxes, 100);
    std::printf("%ld point checks, %ld empty boxes\n", checked, empty_boxes);
}

// Degenerate inputs: undefined points report defined = false with finite fields, images
// have no NaN, and irradiance is never NaN.
TEST(TwoVertexMap, DegenerateInputsGiveNoNan) {
    std::mt19937_64 rng(5);
    const Draw d = draw(rng, ct::TwoChain::TT, 1.5);
    // d1 parallel to T2's plane: T2 contains the ray direction.
    ChainVertex flat2 = d.second;
    const TwoVertexPoint p0 =
        evaluate_two_vertex(d.first, d.second, d.setup.light, d.setup.receiver, d.u1, d.v1);
    flat2.tri.p0 = p0.x1 + 0.5 * p0.d1;
    flat2.tri.e1 = p0.d1;
    const TwoVertexPoint p1 =
        evaluate_two_vertex(d.first, flat2, d.setup.light, d.setup.receiver, d.u1, d.v1);
    // kappa2 is 0 up to rounding: defined or not depends on the last bit (and so does
    // admissibility); either way nothing non-finite may come out.
    EXPECT_TRUE(!p1.defined || finite_point(p1));
    EXPECT_FALSE(std::isnan(p1.irradiance));
    // The light at x1, a zero normal, a zero-area receiver.
    ChainVertex zero_n = d.first;
    zero_n.tri.n0 = zero_n.tri.dn1 = zero_n.tri.dn2 = Vec3(0.0);
    geometry::Receiver flat_rec = d.setup.receiver;
    flat_rec.edge_v = flat_rec.edge_u;
    for (const TwoVertexPoint& p :
         {evaluate_two_vertex(d.first, d.second, p0.x1, d.setup.receiver, d.u1, d.v1),
          evaluate_two_vertex(zero_n, d.second, d.setup.light, d.setup.receiver, d.u1, d.v1),
          evaluate_two_vertex(d.first, d.second, d.setup.light, flat_rec, d.u1, d.v1)}) {
        EXPECT_FALSE(p.defined);
        EXPECT_FALSE(p.admissible);
        EXPECT_FALSE(std::isnan(p.irradiance));
    }
    const bounds::Box whole{0.0, 0.0, 1.0, 1.0};
    for (const TwoVertexBranch br :
         {TwoVertexBranch{true, true}, TwoVertexBranch{false, false}})
        for (const TwoVertexBoxImage& m :
             {evaluate_two_vertex_box(d.first, flat2, d.setup.light, d.setup.receiver, whole,
                                      br),
              evaluate_two_vertex_box(zero_n, d.second, d.setup.light, d.setup.receiver, whole,
                                      br),
              evaluate_two_vertex_box(d.first, d.second, d.setup.light, flat_rec, whole, br),
              evaluate_two_vertex_box(d.first, d.second, p0.x1, d.setup.receiver, whole, br)}) {
            const Interval all[] = {m.u2, m.v2, m.u3, m.v3, m.du3[0], m.dv3[1], m.det, m.tau2};
            for (const Interval& x : all)
                EXPECT_TRUE(no_nan(x));
        }
}

}  // namespace
}  // namespace caustics::solve

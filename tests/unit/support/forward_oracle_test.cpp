// SPDX-License-Identifier: Apache-2.0
// Oracle forward map and FD irradiance: mirror, Snell, TIR, energy, scale, admissibility.
#include "tests/support/forward_oracle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include "tests/support/path_sampler.h"
#include "tests/support/procedural_meshes.h"

namespace caustics::testing {
namespace {

Real uniform(std::mt19937_64& rng, Real lo, Real hi) {
    return lo + (hi - lo) * static_cast<Real>(rng() >> 11) * 0x1.0p-53;
}

// A large receiver in the plane y = height, normal -y (edge_u = +x, edge_v = +z).
geometry::Receiver horizontal_receiver(Real height, Real half = 10.0) {
    return geometry::Receiver{Vec3(-half, height, -half), Vec3(2 * half, 0, 0),
                              Vec3(0, 0, 2 * half)};
}

OracleSetup setup_of(const Vec3& light, const geometry::Receiver& rec, SpecularEvent e,
                     Real ior = 1.5, int res = 16) {
    OracleSetup s;
    s.light = light;
    s.receiver = rec;
    s.event = e;
    s.ior = ior;
    s.res = res;
    return s;
}

// Solid angle of triangle (a, b, c) seen from p (Van Oosterom and Strackee 1983).
Real solid_angle(const Vec3& p, const Vec3& a0, const Vec3& b0, const Vec3& c0) {
    const Vec3 a = a0 - p, b = b0 - p, c = c0 - p;
    const Real la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const Real num = std::fabs(glm::dot(a, glm::cross(b, c)));
    const Real den =
        la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
    return 2.0 * std::atan2(num, den);
}

// A plane mirror images the light at pL' = pL - 2 ((pL - P0) . n) n; the irradiance at x2
// is that of a point light at pL': |n_r . (x2 - pL')| / |x2 - pL'|^3.
TEST(FlatMirror, FdIrradianceMatchesMirrorImageFormula) {
    int checked = 0, unreliable = 0;
    Real worst = 0.0;
    for (int trial = 0; trial < 20; ++trial) {
        std::mt19937_64 rng(static_cast<std::uint64_t>(trial));
        const Vec3 center(uniform(rng, -0.5, 0.5), uniform(rng, -0.2, 0.2),
                          uniform(rng, -0.5, 0.5));
        const geometry::Mesh mirror =
            square_mirror(center, uniform(rng, 0.3, 1.5), uniform(rng, -35.0, 35.0));
        const Vec3 light(uniform(rng, -1, 1), uniform(rng, 2.5, 6), uniform(rng, -1, 1));
        geometry::Receiver rec = horizontal_receiver(uniform(rng, 1.0, 2.0), 20.0);
        rec.edge_u.y = uniform(rng, -3, 3);  // tilt the receiver about its centre too
        rec.edge_v.y = uniform(rng, -3, 3);
        rec.origin.y -= 0.5 * (rec.edge_u.y + rec.edge_v.y);
        const OracleSetup setup = setup_of(light, rec, SpecularEvent::reflection);
        const Vec3 n = mirror.normal(0, 0);
        const Vec3 image = light - 2.0 * glm::dot(light - mirror.position(0, 0), n) * n;
        SampleStats stats;
        const auto samples =
            sample_paths(triangle_refs(mirror, 0), setup, 200, 1000 + trial, {}, &stats);
        EXPECT_GT(stats.admissible, 50u) << "trial " << trial;
        unreliable += static_cast<int>(stats.unreliable);
        for (const PathSample& s : samples) {
            if (!s.irradiance.reliable)
                continue;
            const Vec3 d = s.hit.x2 - image;
            const Real expected =
                std::fabs(glm::dot(rec.normal(), d)) / std::pow(glm::length(d), 3.0);
            const Real rel = std::fabs(s.irradiance.value - expected) / expected;
            worst = std::max(worst, rel);
            EXPECT_LT(rel, 1e-6) << "trial " << trial << " u " << s.u << " v " << s.v;
            EXPECT_LT(s.irradiance.error, 1e-6 * expected);
            ++checked;
        }
    }
    EXPECT_EQ(unreliable, 0);  // a plane mirror has no fold
    EXPECT_GT(checked, 2000);
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", worst);
    RecordProperty("worst_relative_error", text);
}

// Refraction obeys eta sin(theta_i) = sin(theta_t), stays in the plane of incidence and
// crosses the interface, for random curved-normal triangles, both sides, ior > 1 and < 1.
TEST(Refraction, SnellInvariantsOnRandomSamples) {
    int checked = 0, entering = 0, exiting = 0;
    for (int trial = 0; trial < 200; ++trial) {
        std::mt19937_64 rng(static_cast<std::uint64_t>(trial));
        SpecularTriangle tri;
        for (Vec3& p : tri.p)
            p = Vec3(uniform(rng, -1, 1), uniform(rng, -0.2, 0.2), uniform(rng, -1, 1));
        for (Vec3& n : tri.n)
            n = glm::normalize(
                Vec3(uniform(rng, -0.4, 0.4), 1.0, uniform(rng, -0.4, 0.4)));
        const Real ior =
            trial % 3 == 0 ? uniform(rng, 0.5, 0.95) : uniform(rng, 1.05, 2.4);
        const Real side = trial % 2 == 0 ? 1.0 : -1.0;
        const Vec3 light(uniform(rng, -2, 2), side * uniform(rng, 1, 4),
                         uniform(rng, -2, 2));
        const OracleSetup setup = setup_of(light, horizontal_receiver(-side * 3.0, 100.0),
                                           SpecularEvent::refraction, ior);
        for (int k = 0; k < 20; ++k) {
            Real u = uniform(rng, 0, 1), v = uniform(rng, 0, 1);
            if (u + v > 1) {
                u = 1 - u;
                v = 1 - v;
            }
            const auto hit = extend_one_bounce(tri, u, v, setup);
            const Vec3 d = glm::normalize(tri.point(u, v) - light);
            const Vec3 n = glm::normalize(tri.shading_normal(u, v));
            const Real cos_i = std::fabs(glm::dot(d, n));
            const Real eta = glm::dot(d, n) < 0.0 ? 1.0 / ior : ior;
            const Real sin_i = std::sqrt(std::max(0.0, 1.0 - cos_i * cos_i));
            if (eta * sin_i > 1.0) {
                EXPECT_FALSE(hit.has_value()) << "TIR must be undefined";
                continue;
            }
            ASSERT_TRUE(hit.has_value());
            EXPECT_NEAR(hit->eta, eta, 1e-15);
            EXPECT_EQ(hit->entering, glm::dot(d, n) < 0.0);
            const Vec3 t = hit->outgoing;
            EXPECT_NEAR(glm::length(t), 1.0, 1e-14);
            const Real sin_t = glm::length(glm::cross(t, n));
            EXPECT_NEAR(eta * sin_i, sin_t, 1e-12);
            EXPECT_NEAR(glm::dot(glm::cross(d, n), t), 0.0, 1e-12);  // coplanar
            EXPECT_GT(glm::dot(t, n) * glm::dot(d, n), 0.0);         // crosses
            (hit->entering ? entering : exiting)++;
            ++checked;
        }
    }
    EXPECT_GT(checked, 3000);
    EXPECT_GT(entering, 1000);
    EXPECT_GT(exiting, 1000);
}

// Exiting a denser medium (eta = ior = 1.5) beyond the critical angle asin(1/1.5) is
// total internal reflection: not admissible; just below it is admissible.
TEST(Refraction, TotalInternalReflectionRejectedBeyondCriticalAngle) {
    const geometry::Mesh slab = square_mirror(Vec3(0.0), 5.0);  // y = 0, normal +y
    const SpecularTriangle tri = specular_triangle(slab, 0);
    const Real ior = 1.5;
    const Real critical = std::asin(1.0 / ior);
    const OracleSetup base = setup_of(Vec3(0.0), horizontal_receiver(3.0, 1000.0),
                                      SpecularEvent::refraction, ior);
    const Real u = 0.3, v = 0.3;
    const Vec3 x1 = tri.point(u, v);
    for (Real theta : {0.0, 0.3, critical - 1e-3, critical + 1e-3, 0.9, 1.3}) {
        for (bool exiting : {true, false}) {
            OracleSetup setup = base;
            // Light at distance 2 from x1, incidence angle theta, below (exiting) or
            // above.
            const Real y = exiting ? -2.0 * std::cos(theta) : 2.0 * std::cos(theta);
            setup.light = x1 + Vec3(-2.0 * std::sin(theta), y, 0.0);
            if (!exiting)
                setup.receiver = horizontal_receiver(-3.0, 1000.0);
            const auto hit = trace_one_bounce(tri, u, v, setup);
            const bool tir = exiting && theta > critical;
            EXPECT_EQ(hit.has_value(), !tir)
                << "theta " << theta << " exiting " << exiting;
            if (hit) {
                EXPECT_EQ(hit->entering, !exiting);
            }
        }
    }
}

// Flux conservation through a flat interface: integrating the FD irradiance over the
// receiver (fine grid, each point inverted by Newton) gives the solid angle of the
// triangle seen from the light (unit intensity, Fresnel 1).
TEST(Refraction, IrradianceIntegratesToTriangleSolidAngle) {
    for (int trial = 0; trial < 3; ++trial) {
        std::mt19937_64 rng(static_cast<std::uint64_t>(trial));
        const Vec3 up(0, 1, 0);
        SpecularTriangle tri{
            {Vec3(-0.1, 0, -0.08), Vec3(0.12, 0, -0.05), Vec3(0.02, 0, 0.11)},
            {up, up, up}};
        std::swap(tri.p[1], tri.p[2]);  // any winding: T has no geometric side rule
        const Vec3 light(uniform(rng, -0.5, 0.5), uniform(rng, 1.0, 2.0),
                         uniform(rng, -0.5, 0.5));
        const Real ior = trial == 2 ? 0.8 : 1.5;
        const OracleSetup setup = setup_of(light, horizontal_receiver(-1.0, 4.0),
                                           SpecularEvent::refraction, ior);
        // Bounding box of the image from its boundary.
        Vec2 lo(1e9), hi(-1e9);
        for (int e = 0; e < 3; ++e) {
            for (int k = 0; k <= 200; ++k) {
                const Real t = k / 200.0;
                const Vec2 uv =
                    e == 0 ? Vec2(t, 0) : (e == 1 ? Vec2(1 - t, t) : Vec2(0, t));
                const auto hit = trace_one_bounce(tri, uv.x, uv.y, setup);
                ASSERT_TRUE(hit.has_value());
                lo = glm::min(lo, Vec2(hit->u2, hit->v2));
                hi = glm::max(hi, Vec2(hit->u2, hit->v2));
            }
        }
        const auto c0 = trace_one_bounce(tri, 1.0 / 3, 1.0 / 3, setup);
        ASSERT_TRUE(c0.has_value());
        const int n = 300;
        const Vec2 cell = (hi - lo) / static_cast<Real>(n);
        const Real cell_area = setup.receiver.area() * cell.x * cell.y;
        Real flux = 0.0;
        int inside = 0;
        Vec2 seed(1.0 / 3);
        for (int i = 0; i < n; ++i) {
            for (int j = 0; j < n; ++j) {
                const Vec2 target = lo + Vec2(i + 0.5, j + 0.5) * cell;
                auto uv = solve_path(tri, setup, target, seed);
                if (!uv)
                    uv = solve_path(tri, setup, target, Vec2(1.0 / 3));
                ASSERT_TRUE(uv.has_value());
                if (uv->x < 0 || uv->y < 0 || uv->x + uv->y > 1)
                    continue;
                seed = *uv;
                const IrradianceEstimate e = irradiance_fd(tri, uv->x, uv->y, setup);
                ASSERT_TRUE(e.reliable);
                flux += e.value * cell_area;
                ++inside;
            }
        }
        const Real omega = solid_angle(light, tri.p[0], tri.p[1], tri.p[2]);
        EXPECT_GT(inside, 20000);
        EXPECT_NEAR(flux / omega, 1.0, 3e-3) << "trial " << trial;
    }
}

// Scaling positions, light and receiver by s leaves (u2, v2) unchanged and scales E by
// 1 / s^2, for both events on a wavy (curved-normal) sheet.
TEST(ScaleInvariance, IrradianceScalesAsInverseSquare) {
    const geometry::Mesh sheet = wavy_sheet(4, 0.08, 1.0, Vec3(0.0), 1.0);
    for (SpecularEvent event : {SpecularEvent::reflection, SpecularEvent::refraction}) {
        const Real rec_y = event == SpecularEvent::reflection ? 2.0 : -1.5;
        const OracleSetup setup =
            setup_of(Vec3(0.3, 3.0, 0.2), horizontal_receiver(rec_y, 3.0), event, 1.5);
        const auto base = sample_paths(triangle_refs(sheet, 0), setup, 400, 7);
        ASSERT_GT(base.size(), 100u);
        for (Real s : {0.01, 3.7, 1000.0}) {
            const auto scaled_samples = sample_paths(triangle_refs(scaled(sheet, s), 0),
                                                     scaled(setup, s), 400, 7);
            ASSERT_EQ(scaled_samples.size(), base.size()) << "s " << s;
            for (std::size_t k = 0; k < base.size(); ++k) {
                const PathSample& a = base[k];
                const PathSample& b = scaled_samples[k];
                ASSERT_EQ(a.triangle, b.triangle);
                EXPECT_EQ(a.u, b.u);
                EXPECT_NEAR(a.u2, b.u2, 1e-9);
                EXPECT_NEAR(a.v2, b.v2, 1e-9);
                if (!a.irradiance.reliable)
                    continue;
                EXPECT_NEAR(b.irradiance.value * s * s / a.irradiance.value, 1.0, 1e-6)
                    << "s " << s << " sample " << k;
            }
        }
    }
}

// R admissibility: light on the shading side and the same geometric side, ray ahead,
// hit inside the receiver, barycentrics inside a non-degenerate triangle.
TEST(Reflection, AdmissibilityRules) {
    const geometry::Mesh mirror = square_mirror(Vec3(0.0), 1.0);
    const SpecularTriangle tri = specular_triangle(mirror, 0);
    const OracleSetup above =
        setup_of(Vec3(0.1, 3, 0.2), horizontal_receiver(2.0), SpecularEvent::reflection);
    EXPECT_TRUE(trace_one_bounce(tri, 0.3, 0.3, above).has_value());
    EXPECT_TRUE(trace_one_bounce(tri, 0.0, 0.0, above).has_value());  // closed corner
    EXPECT_FALSE(trace_one_bounce(tri, -0.01, 0.3, above).has_value());
    EXPECT_FALSE(trace_one_bounce(tri, 0.6, 0.41, above).has_value());

    OracleSetup below = above;  // light behind the shading normal
    below.light = Vec3(0.1, -3, 0.2);
    below.receiver = horizontal_receiver(-2.0);
    EXPECT_FALSE(trace_one_bounce(tri, 0.3, 0.3, below).has_value());

    OracleSetup behind = above;  // receiver plane behind the reflected ray (tau < 0)
    behind.receiver = horizontal_receiver(-2.0);
    const auto ext = extend_one_bounce(tri, 0.3, 0.3, behind);
    ASSERT_TRUE(ext.has_value());
    EXPECT_LT(ext->tau, 0.0);
    EXPECT_FALSE(trace_one_bounce(tri, 0.3, 0.3, behind).has_value());

    OracleSetup small = above;  // ray ahead but off the receiver's [0,1]^2
    small.receiver = geometry::Receiver{Vec3(5, 2, 5), Vec3(1, 0, 0), Vec3(0, 0, 1)};
    EXPECT_FALSE(trace_one_bounce(tri, 0.3, 0.3, small).has_value());

    // The side rule does not depend on the winding (a sign product) ...
    geometry::Mesh reversed = mirror;
    reverse_winding(reversed);
    EXPECT_TRUE(trace_one_bounce(specular_triangle(reversed, 0), 0.3, 0.3, above));
    // ... but rejects a light in front of a strongly tilted shading normal yet behind the
    // geometric plane: n . d0 < 0 while (g . (pL - x1)) (g . n) < 0.
    const Vec3 tilted = glm::normalize(Vec3(1.0, 0.2, 0.0));
    SpecularTriangle grazing = tri;
    grazing.n = {tilted, tilted, tilted};
    OracleSetup low = above;
    low.light = grazing.point(0.3, 0.3) + 5.0 * Vec3(1.0, -0.1, 0.0);
    const auto graze_hit = extend_one_bounce(grazing, 0.3, 0.3, low);
    ASSERT_TRUE(graze_hit.has_value());
    EXPECT_TRUE(graze_hit->entering);
    EXPECT_FALSE(graze_hit->side_ok);
    EXPECT_FALSE(trace_one_bounce(grazing, 0.3, 0.3, low).has_value());
    low.light = grazing.point(0.3, 0.3) + 5.0 * Vec3(1.0, 0.1, 0.0);  // above the plane
    const auto ok_hit = extend_one_bounce(grazing, 0.3, 0.3, low);
    ASSERT_TRUE(ok_hit.has_value());
    EXPECT_TRUE(ok_hit->side_ok);

    // Normals flipped: light above is behind them; flipping the winding too and moving
    // the light below makes the mirror work from the other side.
    geometry::Mesh flipped = mirror;
    flip_normals(flipped);
    EXPECT_FALSE(trace_one_bounce(specular_triangle(flipped, 0), 0.3, 0.3, above));
    reverse_winding(flipped);
    EXPECT_TRUE(trace_one_bounce(specular_triangle(flipped, 0), 0.3, 0.3, below));

    // Degenerate triangles carry no admissible paths and no flux, for both events.
    const SpecularTriangle flat = specular_triangle(zero_area_triangle(), 0);
    OracleSetup t_setup = above;
    t_setup.event = SpecularEvent::refraction;
    EXPECT_FALSE(trace_one_bounce(flat, 0.3, 0.3, above).has_value());
    EXPECT_FALSE(trace_one_bounce(flat, 0.3, 0.3, t_setup).has_value());
    EXPECT_EQ(irradiance_fd(flat, 0.3, 0.3, above).value, 0.0);
}

// The brief's explicit signature equals the setup overload.
TEST(Reflection, ExplicitSignatureMatchesSetupOverload) {
    const SpecularTriangle tri = specular_triangle(wavy_sheet(2, 0.1), 3);
    const geometry::Receiver rec = horizontal_receiver(2.0);
    const auto a = trace_one_bounce(tri, 0.2, 0.5, Vec3(0, 3, 0), rec,
                                    SpecularEvent::reflection, 1.0);
    const auto b = trace_one_bounce(
        tri, 0.2, 0.5, setup_of(Vec3(0, 3, 0), rec, SpecularEvent::reflection));
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->u2, b->u2);
    EXPECT_EQ(a->v2, b->v2);
    EXPECT_NEAR(glm::length(a->x2 - rec.point(a->u2, a->v2)), 0.0, 1e-12);
    EXPECT_NEAR(glm::length(a->x1 + a->tau * a->outgoing - a->x2), 0.0, 1e-12);
    EXPECT_NEAR(a->r, glm::length(a->x1 - Vec3(0, 3, 0)), 1e-15);
}

}  // namespace
}  // namespace caustics::testing

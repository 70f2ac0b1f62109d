// SPDX-License-Identifier: Apache-2.0
// The T chain through the estimator against a closed form: a point light a above a flat
// glass interface (ior n), floor receiver b below it. By symmetry about the light's
// vertical axis, a floor point at radial distance rho is reached by the ray of polar
// angle theta with rho(theta) = a tan(theta) + b tan(theta_t), sin(theta_t) = sin(theta)
// / n, and (flux per floor area, dw = sin(theta) dtheta dphi, dA = rho drho dphi)
//   E = I (1 - F(theta)) sin(theta) / (rho drho/dtheta),
//   drho/dtheta = a / cos^2(theta) + b / cos^2(theta_t) * cos(theta) / (n cos(theta_t)),
// with the textbook unpolarized Fresnel F for air -> glass. No eta^2: E is a flux ratio.
#include "client/render/caustic_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <glm/geometric.hpp>

#include "tests/unit/client/render/render_fixtures.h"

namespace caustics::render {
namespace {

constexpr const char* k_scene = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.2, 2.0, 0.1], "intensity": [10, 20, 30]}],
  "materials": {"glass": {"type": "dielectric", "ior": 1.5},
                "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [
    {"quad": {"origin": [-1, 1, -1], "edge_u": [0, 0, 2], "edge_v": [2, 0, 0]},
     "material": "glass"},
    {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 32, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

double fresnel_air_to(double n2, double cos_i) {
    const double sin_t = std::sqrt(1.0 - cos_i * cos_i) / n2;
    const double cos_t = std::sqrt(1.0 - sin_t * sin_t);
    const double rs = (cos_i - n2 * cos_t) / (cos_i + n2 * cos_t);
    const double rp = (cos_t - n2 * cos_i) / (cos_t + n2 * cos_i);
    return 0.5 * (rs * rs + rp * rp);
}

struct Radial {
    double theta = 0.0, e = 0.0;  // polar angle of the ray, E per unit intensity
    double r1 = 0.0;              // radial distance where it crosses the interface
};

Radial closed_form(double a, double b, double n, double rho) {
    auto rho_of = [&](double th) {
        return a * std::tan(th) + b * std::tan(std::asin(std::sin(th) / n));
    };
    double lo = 0.0, hi = 0.5 * M_PI - 1e-12;
    for (int it = 0; it < 200 && hi - lo > 1e-16; ++it) {
        const double mid = 0.5 * (lo + hi);
        (rho_of(mid) < rho ? lo : hi) = mid;
    }
    Radial r;
    r.theta = 0.5 * (lo + hi);
    const double ct = std::cos(r.theta), st = std::sin(r.theta);
    const double tt = std::asin(st / n), ctt = std::cos(tt);
    const double drho = a / (ct * ct) + b / (ctt * ctt) * ct / (n * ctt);
    r.e = (1.0 - fresnel_air_to(n, ct)) * st / (rho * drho);
    r.r1 = a * std::tan(r.theta);
    return r;
}

TEST(FlatRefraction, TransmittedCausticMatchesRadialClosedForm) {
    testing::TempDir dir;
    auto ts = testing::build_scene(k_scene, dir.path());
    ASSERT_TRUE(ts);
    ASSERT_EQ(ts->tables.size(), 1u);
    ASSERT_EQ(ts->tables[0].chain(), scene::Chain::T);
    IntegratorOptions eo, p1;
    eo.mode = RenderMode::enumerate;
    p1.gamma.value = INFINITY;
    const CausticEstimator en(ts->scene, *ts->embree, ts->tables, eo);
    const CausticEstimator bd(ts->scene, *ts->embree, ts->tables, p1);
    const Vec3 light(0.2, 2.0, 0.1), intensity(10, 20, 30);
    const double a = 1.0, b = 1.0, n = 1.5;
    std::mt19937_64 gen(808);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    int lit = 0, dark = 0;
    IntegratorStats st;
    for (int k = 0; k < 400; ++k) {
        const Vec3 x(u(gen), 0.0, u(gen));
        const Vec3 radial(x.x - light.x, 0.0, x.z - light.z);
        const double rho = glm::length(radial);
        if (rho < 1e-3)
            continue;
        const Radial r = closed_form(a, b, n, rho);
        const Vec3 p = Vec3(light.x, 1.0, light.z) + radial * (r.r1 / rho);
        const double margin = std::min({1.0 - std::fabs(p.x), 1.0 - std::fabs(p.z)});
        if (std::fabs(margin) < 1e-6 || std::fabs(p.x - p.z) < 1e-9)
            continue;  // at the glass outline or its diagonal
        const Spectrum want = margin > 0.0 ? intensity * r.e : Spectrum(0.0);
        SampleRng rng(5, static_cast<std::uint64_t>(k), 0);
        const Spectrum got_e = en.irradiance(0, x, ReceiverSide::front, rng, &st);
        const Spectrum got_b = bd.irradiance(0, x, ReceiverSide::front, rng, &st);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(got_e[c], want[c], 1e-9 * want[c]) << "point " << k << " ch " << c;
            EXPECT_NEAR(got_b[c], want[c], 1e-9 * want[c]) << "point " << k << " ch " << c;
        }
        (margin > 0.0 ? lit : dark)++;
    }
    std::printf("[flat refraction] %d lit, %d dark points; tuples %llu paths %llu\n", lit, dark,
                static_cast<unsigned long long>(st.tuples_solved),
                static_cast<unsigned long long>(st.paths_found));
    EXPECT_GT(lit, 50);
    EXPECT_GT(dark, 50);
}

}  // namespace
}  // namespace caustics::render

// SPDX-License-Identifier: Apache-2.0
// Integrator::radiance on camera rays against closed forms: direct light on a diffuse
// quad (albedo / pi I cos / d^2, one- and two-sided, shadowed), a camera ray via a gold
// mirror (F(cos) times the direct light at the floor point it reaches), and a camera ray
// refracted into glass ((1 - F) / eta^2 of the radiance inside, with reflect/refract
// chosen with probability F: each sample is 0 or 1 / eta^2 of it).
#include "client/render/integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <glm/geometric.hpp>

#include "tests/unit/client/render/render_fixtures.h"

namespace caustics::render {
namespace {

using testing::build_scene;

constexpr double k_inv_pi = std::numbers::inv_pi;

// albedo / pi * I * |cos| / d^2 at point q (normal n) from a point light at l.
Spectrum lambert_direct(const Vec3& albedo, const Vec3& intensity, const Vec3& l,
                        const Vec3& q, const Vec3& n) {
    const Vec3 d = l - q;
    const double d2 = glm::dot(d, d);
    return albedo * k_inv_pi * intensity * (std::fabs(glm::dot(d, n)) / std::sqrt(d2) / d2);
}

void expect_rel(const Spectrum& got, const Spectrum& want, double rel, const std::string& what) {
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(got[c], want[c], rel * std::fabs(want[c])) << what << " channel " << c;
}

// Floor y = 0 (normal +y), a light above and one below, a black occluder above.
std::string floor_scene(bool two_sided) {
    return std::string(R"({
      "format": "caustics-scene/1",
      "lights": [{"type": "point", "position": [0.3, 1.2, -0.1], "intensity": [3, 4, 5]},
                 {"type": "point", "position": [-0.2, -0.9, 0.4], "intensity": [7, 6, 5]}],
      "materials": {"floor": {"type": "diffuse", "albedo": [0.2, 0.4, 0.8]},
                    "black": {"type": "diffuse", "albedo": [0, 0, 0]}},
      "objects": [
        {"quad": {"origin": [-2, 0, 2], "edge_u": [4, 0, 0], "edge_v": [0, 0, -4]},
         "material": "floor", "two_sided": )") +
           (two_sided ? "true" : "false") + R"(},
        {"quad": {"origin": [0, 0.6, -0.5], "edge_u": [0, 0, 0.5], "edge_v": [0.5, 0, 0]},
         "material": "black"}
      ]
    })";
}

TEST(RadianceDirect, DiffuseQuadOneAndTwoSidedWithShadow) {
    testing::TempDir dir;
    const Vec3 la(0.3, 1.2, -0.1), ia(3, 4, 5), lb(-0.2, -0.9, 0.4), ib(7, 6, 5);
    const Vec3 albedo(0.2, 0.4, 0.8), up(0, 1, 0);
    auto in_occ = [](const Vec3& p) { return p.x > 0 && p.x < 0.5 && p.z > -0.5 && p.z < 0; };
    for (const bool two_sided : {false, true}) {
        auto ts = build_scene(floor_scene(two_sided), dir.path(), false);
        ASSERT_TRUE(ts);
        auto in = Integrator::create(ts->scene, *ts->embree, {}, {});
        ASSERT_TRUE(in);
        std::mt19937_64 gen(99);
        std::uniform_real_distribution<double> u(-1.5, 1.5);
        int lit = 0, shadowed = 0;
        for (int k = 0; k < 300; ++k) {
            const Vec3 q(u(gen), 0.0, u(gen));
            const bool above = k % 2 == 0;
            const Vec3 c(u(gen), above ? 1.5 : -1.5, u(gen));
            // Where the camera ray and the upper light's shadow ray cross y = 0.6.
            const Vec3 cam_at = c + (q - c) * ((c.y - 0.6) / (c.y - q.y));
            const Vec3 sh_at = q + (la - q) * (0.6 / la.y);
            if (above && in_occ(cam_at))
                continue;  // the camera sees the black occluder
            Spectrum want(0.0);
            if (above && !in_occ(sh_at))
                want = lambert_direct(albedo, ia, la, q, up);
            if (above && in_occ(sh_at))
                ++shadowed;
            if (!above && two_sided)
                want = lambert_direct(albedo, ib, lb, q, up);
            SampleRng rng(1, static_cast<std::uint64_t>(k), 0);
            const Ray ray{c, glm::normalize(q - c)};
            const RadianceSample got = in->radiance(ray, rng, nullptr);
            expect_rel(got.total, want, 1e-12,
                       "two_sided " + std::to_string(two_sided) + " ray " + std::to_string(k));
            EXPECT_EQ(got.caustic, Spectrum(0.0));  // not a receiver
            lit += want.x > 0.0;
        }
        EXPECT_GT(lit, 100);
        EXPECT_GT(shadowed, 3);
    }
}

// Floor y = 0, a vertical gold mirror x = 2 facing -x, one light.
constexpr const char* k_mirror_floor = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.5, 1.5, 0.3], "intensity": [10, 20, 30]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.6, 0.7]}
  },
  "objects": [
    {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor"},
    {"quad": {"origin": [2, 0, -1], "edge_u": [0, 0, 2], "edge_v": [0, 2, 0]},
     "material": "gold"}
  ]
})";

TEST(RadianceConductor, MirrorRayEqualsFresnelTimesDirectAtTheFloorPoint) {
    testing::TempDir dir;
    auto ts = build_scene(k_mirror_floor, dir.path(), false);
    ASSERT_TRUE(ts);
    auto in = Integrator::create(ts->scene, *ts->embree, {}, {});
    ASSERT_TRUE(in);
    const Vec3 l(0.5, 1.5, 0.3), i(10, 20, 30), albedo(0.5, 0.6, 0.7);
    const Vec3 eta(0.143, 0.375, 1.442), kk(3.982, 2.385, 1.603);
    const Vec3 c(0.0, 1.0, 0.0);
    std::mt19937_64 gen(5);
    std::uniform_real_distribution<double> uy(0.3, 1.7), uz(-0.7, 0.7);
    int checked = 0;
    for (int k = 0; k < 200; ++k) {
        const Vec3 m(2.0, uy(gen), uz(gen));
        const Vec3 d = glm::normalize(m - c);
        const Vec3 r(-d.x, d.y, d.z);  // mirror about x
        Spectrum want(0.0);
        if (r.y < 0.0) {
            const Vec3 q = m + r * (-m.y / r.y);
            if (std::fabs(q.x) < 3.0 && std::fabs(q.z) < 3.0)
                want = fresnel_conductor(d.x, eta, kk) *
                       lambert_direct(albedo, i, l, q, Vec3(0, 1, 0));
        }
        SampleRng rng(1, static_cast<std::uint64_t>(k), 0);
        const RadianceSample got = in->radiance(Ray{c, d}, rng, nullptr);
        expect_rel(got.total, want, 1e-11, "ray " + std::to_string(k));
        EXPECT_EQ(got.caustic, Spectrum(0.0));
        checked += want.x > 0.0;
    }
    EXPECT_GT(checked, 50);
    // The mirror's back (the solver's R paths and camera paths are one-sided alike).
    SampleRng rng(1, 0, 0);
    const RadianceSample back =
        in->radiance(Ray{Vec3(3.0, 1.0, 0.0), glm::normalize(Vec3(-1.0, -0.2, 0.1))}, rng,
                     nullptr);
    EXPECT_EQ(back.total, Spectrum(0.0));
}

// Glass half-space below y = 1 (one interface), floor y = 0 and the light inside it.
constexpr const char* k_glass_floor = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.3, 0.5, 0.2], "intensity": [2, 3, 4]}],
  "materials": {"glass": {"type": "dielectric", "ior": 1.5},
                "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [
    {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor"},
    {"quad": {"origin": [-3, 1, -3], "edge_u": [0, 0, 6], "edge_v": [6, 0, 0]},
     "material": "glass"}
  ]
})";

// Unpolarized Fresnel reflectance air -> glass (n1 = 1, n2), textbook form.
double fresnel_air_to(double n2, double cos_i) {
    const double sin_t = std::sqrt(1.0 - cos_i * cos_i) / n2;
    const double cos_t = std::sqrt(1.0 - sin_t * sin_t);
    const double rs = (cos_i - n2 * cos_t) / (cos_i + n2 * cos_t);
    const double rp = (cos_t - n2 * cos_i) / (cos_t + n2 * cos_i);
    return 0.5 * (rs * rs + rp * rp);
}

TEST(RadianceDielectric, RefractedCameraRayCarriesOneMinusFOverEtaSquared) {
    testing::TempDir dir;
    auto ts = build_scene(k_glass_floor, dir.path(), false);
    ASSERT_TRUE(ts);
    auto in = Integrator::create(ts->scene, *ts->embree, {}, {});
    ASSERT_TRUE(in);
    const double n2 = 1.5;
    const Vec3 l(0.3, 0.5, 0.2), i(2, 3, 4), c(0.0, 2.0, 0.0);
    std::mt19937_64 gen(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < 6; ++k) {
        const Vec3 p(u(gen), 1.0, u(gen));  // where the ray meets the glass
        const Vec3 d = glm::normalize(p - c);
        // Snell: the tangential part scales by 1 / n2.
        const Vec3 th = Vec3(d.x, 0.0, d.z) / n2;
        const Vec3 t(th.x, -std::sqrt(1.0 - glm::dot(th, th)), th.z);
        const Vec3 q = p + t * (1.0 / -t.y);
        const Spectrum inside = lambert_direct(Vec3(0.5), i, l, q, Vec3(0, 1, 0));
        const double f = fresnel_air_to(n2, -d.y);
        constexpr int n = 4000;
        int refracted = 0;
        for (int s = 0; s < n; ++s) {
            SampleRng rng(3, static_cast<std::uint64_t>(k), static_cast<std::uint64_t>(s));
            const Spectrum got = in->radiance(Ray{c, d}, rng, nullptr).total;
            if (got == Spectrum(0.0))
                continue;  // reflected: the ray escapes
            ++refracted;
            expect_rel(got, inside / (n2 * n2), 1e-10, "ray " + std::to_string(k));
        }
        // Binomial(n, 1 - F): within 5 standard deviations (6 rays: family-wise
        // false-failure probability below 4e-6).
        const double mean = n * (1.0 - f), sd = std::sqrt(n * f * (1.0 - f));
        EXPECT_NEAR(refracted, mean, 5.0 * sd) << "ray " << k << " F " << f;
    }
}

}  // namespace
}  // namespace caustics::render

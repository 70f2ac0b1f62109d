// SPDX-License-Identifier: Apache-2.0
// Area lights (issue 13 layers 1-2): sampling and emitter hits, direct light from a
// small far quad / sphere against the point light of equal intensity (I = L A cos_l for
// the quad, L pi r^2 for the sphere), caustics of a small sphere against the point
// light's enumerate estimate, enumerate irradiance maps against the light tracer (R with
// a quad light, T with a sphere light), and finite values for lights touching the caster.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "client/render/area_caustics.h"
#include "client/render/area_light.h"
#include "client/render/area_lighting.h"
#include "client/render/integrator.h"
#include "client/render/light_tracer.h"
#include "client/render/renderer.h"
#include "tests/support/procedural_meshes.h"
#include "tests/unit/client/render/render_fixtures.h"
#include "tests/unit/client/render/render_test_scenes.h"

namespace caustics::render {
namespace {

namespace ts = testing_scenes;

scene::AreaLight quad_light(const Vec3& o, const Vec3& eu, const Vec3& ev) {
    scene::AreaLight l;
    l.shape = scene::AreaLightShape::quad;
    l.quad = geometry::Receiver{o, eu, ev};
    l.radiance = Vec3(1.0);
    return l;
}

scene::AreaLight sphere_light(const Vec3& c, double r) {
    scene::AreaLight l;
    l.shape = scene::AreaLightShape::sphere;
    l.center = c;
    l.radius = r;
    l.radiance = Vec3(1.0);
    return l;
}

TEST(AreaLightGeometry, QuadSamplesLieOnTheLightAndOnlyItsFrontIsHit) {
    scene::Scene sc;
    sc.area_lights.push_back(quad_light(Vec3(0, 2, 0), Vec3(0.5, 0, 0), Vec3(0, 0, 0.25)));
    const scene::AreaLight& l = sc.area_lights[0];
    SampleRng rng(1, 2, 3);
    for (int k = 0; k < 1000; ++k) {
        const double a = rng.uniform(), b = rng.uniform();
        const AreaLightSample s = sample_area_light(l, a, b);
        EXPECT_DOUBLE_EQ(s.area, 0.125);
        EXPECT_EQ(s.normal, Vec3(0, -1, 0));  // (0.5, 0, 0) x (0, 0, 0.25)
        EXPECT_NEAR(glm::length(s.point - Vec3(0.5 * a, 2, 0.25 * b)), 0.0, 1e-15);
        // From below (the emitting side) the ray to the sample hits it at t = 1.
        const Vec3 below(0.1, 0.0, 0.3);
        const auto hit = nearest_emitter(sc, below, s.point - below, 0.0, 1e30);
        ASSERT_TRUE(hit);
        EXPECT_NEAR(hit->t, 1.0, 1e-12);
        // From above the quad emits nothing towards the ray: no hit.
        const Vec3 above(0.1, 4.0, 0.3);
        EXPECT_FALSE(nearest_emitter(sc, above, s.point - above, 0.0, 1e30));
        // t_max in front of the light: no hit.
        EXPECT_FALSE(nearest_emitter(sc, below, s.point - below, 0.0, 0.999));
    }
    // Beside the quad: no hit.
    EXPECT_FALSE(nearest_emitter(sc, Vec3(0.6, 0, 0.1), Vec3(0, 1, 0), 0.0, 1e30));
}

TEST(AreaLightGeometry, SphereSamplesAreUniformOnTheSurfaceAndItsInsideSeesNothing) {
    scene::Scene sc;
    sc.area_lights.push_back(sphere_light(Vec3(1, 2, 3), 0.5));
    sc.area_lights.push_back(quad_light(Vec3(0, 10, 0), Vec3(0, 0, 5), Vec3(5, 0, 0)));
    const scene::AreaLight& l = sc.area_lights[0];
    SampleRng rng(4, 5, 6);
    constexpr int n = 20000;
    Vec3 mean_normal(0.0);
    for (int k = 0; k < n; ++k) {
        const AreaLightSample s = sample_area_light(l, rng.uniform(), rng.uniform());
        EXPECT_NEAR(s.area, std::numbers::pi, 1e-15);
        EXPECT_NEAR(glm::length(s.point - l.center), 0.5, 1e-15);
        EXPECT_NEAR(glm::length(s.normal - (s.point - l.center) / 0.5), 0.0, 1e-15);
        mean_normal += s.normal / static_cast<double>(n);
    }
    // Uniform on the sphere: each coordinate of the normal has mean 0, variance 1/3.
    for (int c = 0; c < 3; ++c)
        EXPECT_LT(std::abs(mean_normal[c]), 4.5 * std::sqrt(1.0 / 3.0 / n)) << c;
    // From outside, towards the centre: the near surface at distance 2 - 0.5.
    const Vec3 o(1, 2, 5);
    auto hit = nearest_emitter(sc, o, Vec3(0, 0, -2), 0.0, 1e30);
    ASSERT_TRUE(hit);
    EXPECT_EQ(hit->light, 0u);
    EXPECT_NEAR(hit->t, 0.75, 1e-15);
    // The quad faces up ((0,0,5) x (5,0,0) = (0,25,0)): from below only the sphere is hit.
    hit = nearest_emitter(sc, Vec3(1, 0, 3), Vec3(0, 1, 0), 0.0, 1e30);
    ASSERT_TRUE(hit);
    EXPECT_EQ(hit->light, 0u);
    EXPECT_NEAR(hit->t, 1.5, 1e-15);
    hit = nearest_emitter(sc, Vec3(1, 20, 3), Vec3(0, -1, 0), 0.0, 1e30);
    ASSERT_TRUE(hit);
    EXPECT_EQ(hit->light, 1u);  // the quad (seen from above) before the sphere
    EXPECT_NEAR(hit->t, 10.0, 1e-12);
    // Inside the sphere and behind it: no hit.
    EXPECT_FALSE(nearest_emitter(sc, Vec3(1, 2, 3.1), Vec3(0, 0, 1), 0.0, 1e30));
    EXPECT_FALSE(nearest_emitter(sc, o, Vec3(0, 0, 1), 0.0, 1e30));
}

// A floor receiver y = 0 facing up with the given light section.
std::string floor_scene(const std::string& lights) {
    return R"({
  "format": "caustics-scene/1",
  "lights": )" + lights + R"(,
  "materials": {"floor": {"type": "diffuse", "albedo": [0.5, 0.6, 0.7]}},
  "objects": [
    {"quad": {"origin": [-4, 0, 4], "edge_u": [8, 0, 0], "edge_v": [0, 0, -8]},
     "material": "floor", "receiver": true}
  ]
})";
}

Integrator make_integrator(const testing::TestScene& s, RenderMode mode) {
    IntegratorOptions o;
    o.mode = mode;
    auto it = Integrator::create(s.scene, *s.embree, s.tables, o);
    EXPECT_TRUE(it) << it.error().message;
    return std::move(*it);
}

// Radiance of the camera ray from above straight down onto floor point x.
Spectrum floor_radiance(const Integrator& it, const Vec3& x, SampleRng& rng) {
    return it.radiance(Ray{x + Vec3(0.01, 1.0, 0.0), glm::normalize(Vec3(-0.01, -1.0, 0.0))},
                       rng, nullptr)
        .total;
}

const Vec3 k_floor_points[] = {Vec3(0, 0, 0), Vec3(1.5, 0, -0.5), Vec3(-3, 0, 2.5),
                               Vec3(3.5, 0, 3.5)};

TEST(AreaLightDirect, SmallFarQuadMatchesPointLightOfIntensityLACos) {
    // A 1 mm quad 10 m above the floor facing down, L = (1, 2, 3) / A, against the point
    // light at its centre with I = L A = (1, 2, 3) W/sr, times cos_l(x) per point: the
    // quad's intensity towards x is L A cos_l. Relative difference ~ (size / d) ~ 1e-4.
    const double s = 1e-3, area = s * s;
    const Vec3 centre(0.3, 10.0, -0.2);
    char lights[512];
    std::snprintf(lights, sizeof lights,
                  R"([{"type": "quad", "origin": [%.17g, 10, %.17g], "edge_u": [%.17g, 0, 0],
                       "edge_v": [0, 0, %.17g], "radiance": [%.17g, %.17g, %.17g]}])",
                  centre.x - s / 2, centre.z - s / 2, s, s, 1.0 / area, 2.0 / area,
                  3.0 / area);
    testing::TempDir dir;
    const auto area_scene = testing::build_scene(floor_scene(lights), dir.path(), false);
    const auto point_scene = testing::build_scene(
        floor_scene(R"([{"type": "point", "position": [0.3, 10, -0.2], "intensity": [1, 2, 3]}])"),
        dir.path(), false);
    ASSERT_TRUE(area_scene && point_scene);
    ASSERT_EQ(area_scene->scene.area_lights[0].quad.normal(), Vec3(0, -1, 0));
    const Integrator a = make_integrator(*area_scene, RenderMode::enumerate);
    const Integrator p = make_integrator(*point_scene, RenderMode::enumerate);
    SampleRng rng(7, 0, 0);
    for (const Vec3& x : k_floor_points) {
        const Vec3 w = glm::normalize(centre - x);
        const double cos_l = w.y;  // the light's normal is -y, towards x is -w
        const Spectrum ea = floor_radiance(a, x, rng);
        const Spectrum ep = floor_radiance(p, x, rng) * cos_l;
        for (int c = 0; c < 3; ++c) {
            ASSERT_GT(ep[c], 0.0);
            EXPECT_NEAR(ea[c] / ep[c], 1.0, 1e-3) << "x " << x.x << " " << x.z << " ch " << c;
        }
    }
}

TEST(AreaLightDirect, SmallFarSphereMatchesPointLightOfIntensityLPiR2) {
    // r = 1 cm at 5 m, L = I / (pi r^2). Uniform area sampling: half the samples face
    // away (0), so the mean over N samples is compared by a z-test (|z| < 4.5).
    const double r = 0.01;
    char lights[256];
    const double l0 = 1.0 / (std::numbers::pi * r * r);
    std::snprintf(lights, sizeof lights,
                  R"([{"type": "sphere", "center": [-0.5, 5, 0.5], "radius": %.17g,
                       "radiance": [%.17g, %.17g, %.17g]}])",
                  r, l0, 2.0 * l0, 3.0 * l0);
    testing::TempDir dir;
    const auto area_scene = testing::build_scene(floor_scene(lights), dir.path(), false);
    const auto point_scene = testing::build_scene(
        floor_scene(R"([{"type": "point", "position": [-0.5, 5, 0.5], "intensity": [1, 2, 3]}])"),
        dir.path(), false);
    ASSERT_TRUE(area_scene && point_scene);
    const Integrator a = make_integrator(*area_scene, RenderMode::enumerate);
    const Integrator p = make_integrator(*point_scene, RenderMode::enumerate);
    SampleRng rng(8, 0, 0);
    constexpr int n = 20000;
    for (const Vec3& x : k_floor_points) {
        const Spectrum expected = floor_radiance(p, x, rng);
        Spectrum sum(0.0), sum2(0.0);
        for (int k = 0; k < n; ++k) {
            const Spectrum v = floor_radiance(a, x, rng);
            sum += v;
            sum2 += v * v;
        }
        const Spectrum mean = sum / double(n);
        const Spectrum var = (sum2 / double(n) - mean * mean) / double(n - 1);
        for (int c = 0; c < 3; ++c) {
            ASSERT_GT(var[c], 0.0);
            EXPECT_LT(std::abs(mean[c] - expected[c]) / std::sqrt(var[c]), 4.5)
                << "x " << x.x << " " << x.z << " ch " << c << ": " << mean[c] << " vs "
                << expected[c];
        }
    }
}

TEST(AreaLightCamera, CameraSeesTheEmittingSideOnlyAndBeforeTheFirstDiffuseVertex) {
    testing::TempDir dir;
    const auto s = testing::build_scene(
        floor_scene(R"([{"type": "quad", "origin": [-1, 2, -1], "edge_u": [2, 0, 0],
                          "edge_v": [0, 0, 2], "radiance": [1, 2, 3]}])"),
        dir.path(), false);
    ASSERT_TRUE(s);
    const Integrator it = make_integrator(*s, RenderMode::enumerate);
    SampleRng rng(9, 0, 0);
    // From below, looking up at the light's emitting side: exactly L.
    const RadianceSample up = it.radiance(Ray{Vec3(0.2, 1, 0.1), Vec3(0, 1, 0)}, rng, nullptr);
    EXPECT_EQ(up.total, Vec3(1, 2, 3));
    EXPECT_EQ(up.caustic, Vec3(0.0));
    // From above, through the light's back onto the floor: the floor's direct light only,
    // f L cos_x cos_l A / d^2 from a sample on the light (> 0, far below L).
    const RadianceSample down =
        it.radiance(Ray{Vec3(0.2, 3, 0.1), Vec3(0, -1, 0)}, rng, nullptr);
    EXPECT_GT(down.total[0], 0.0);
    EXPECT_LT(down.total[0], 0.5 / std::numbers::pi * 1.0 * 4.0 / 4.0 * 1.0001);
}

TEST(AreaLightCamera, EmitterSeenInAMirrorCarriesTheFresnelFactor) {
    // Camera -> gold mirror (y = 0, facing up) -> quad light (y = 2, facing down): a
    // specular-only camera path that meets the emitter sees F(cos_i) L; no light sample
    // adds to it (the path has no diffuse vertex).
    testing::TempDir dir;
    const auto s = testing::build_scene(R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "quad", "origin": [-2, 2, -2], "edge_u": [4, 0, 0], "edge_v": [0, 0, 4],
              "radiance": [1, 2, 3]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]}
  },
  "objects": [
    {"quad": {"origin": [-1, 0, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2]},
     "material": "gold"}
  ]
})", dir.path(), false);
    ASSERT_TRUE(s);
    const Integrator it = make_integrator(*s, RenderMode::enumerate);
    SampleRng rng(10, 0, 0);
    const Vec3 d = glm::normalize(Vec3(0.3, -1.0, 0.0));
    const RadianceSample r = it.radiance(Ray{Vec3(0.1, 1, 0.2), d}, rng, nullptr);
    const scene::Material& gold = s->scene.materials[0];
    const Spectrum expected = fresnel_conductor(-d.y, gold.eta, gold.k) * Vec3(1, 2, 3);
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(r.total[c], expected[c], 1e-12 * expected[c]) << c;
    EXPECT_EQ(r.caustic, Vec3(0.0));
}

}  // namespace
}  // namespace caustics::render

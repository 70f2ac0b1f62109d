// SPDX-License-Identifier: Apache-2.0
// Caustics of area lights (area_caustics.h): a small sphere light against the point
// light of equal intensity (L pi r^2) on the wavy gold sheet (the point light's enumerate
// estimate over its table), enumerate irradiance maps against the light tracer (R with a
// quad light, T with a sphere light: independent estimators, z-tests as renderer_test),
// bounded mode using the same table-free estimate, and finite values for lights that
// touch the caster.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "client/render/area_caustics.h"
#include "client/render/integrator.h"
#include "client/render/light_tracer.h"
#include "client/render/renderer.h"
#include "tests/support/procedural_meshes.h"
#include "tests/unit/client/render/render_fixtures.h"
#include "tests/unit/client/render/render_test_scenes.h"

namespace caustics::render {
namespace {

namespace ct = caustics::testing;
namespace ts = testing_scenes;

// The wavy gold sheet of renderer_test (y = 0) with a ceiling receiver y = 2 facing
// down, lit by `lights`.
std::string reflect_scene(const std::string& lights) {
    return R"({
  "format": "caustics-scene/1",
  "lights": )" + lights + R"(,
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.6, 0.7]}
  },
  "objects": [
    {"mesh": "sheet.obj", "material": "gold"},
    {"quad": {"origin": [-1.5, 2, -1.5], "edge_u": [3, 0, 0], "edge_v": [0, 0, 3]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";
}

// A wavy glass surface y = 1 over a floor receiver y = 0 facing up, lit by `lights`.
std::string refract_scene(const std::string& lights) {
    return R"({
  "format": "caustics-scene/1",
  "lights": )" + lights + R"(,
  "materials": {
    "glass": {"type": "dielectric", "ior": 1.5},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "sheet.obj", "material": "glass"},
    {"quad": {"origin": [-1, 0, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8}
})";
}

std::unique_ptr<testing::TestScene> make_scene(const std::string& json, const geometry::Mesh& sheet,
                                          const testing::TempDir& dir, bool with_tables) {
    testing::write_obj(sheet, dir.path(), "sheet.obj");
    return testing::build_scene(json, dir.path(), with_tables);
}

Integrator make_integrator(const testing::TestScene& s, RenderMode mode) {
    IntegratorOptions o;
    o.mode = mode;
    auto it = Integrator::create(s.scene, *s.embree, s.tables, o);
    EXPECT_TRUE(it) << it.error().message;
    return std::move(*it);
}

std::string sphere_json(const Vec3& c, double r, const Vec3& radiance) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  R"([{"type": "sphere", "center": [%.17g, %.17g, %.17g], "radius": %.17g,
                       "radiance": [%.17g, %.17g, %.17g]}])",
                  c.x, c.y, c.z, r, radiance.x, radiance.y, radiance.z);
    return buf;
}

TEST(AreaCaustics, SmallSphereMatchesPointLightOfIntensityLPiR2) {
    const Vec3 centre(0.2, 1.0, 0.1), intensity(10, 20, 30);
    const double r = 1e-3;
    testing::TempDir dir;
    const auto point = make_scene(
        reflect_scene(R"([{"type": "point", "position": [0.2, 1.0, 0.1],
                           "intensity": [10, 20, 30]}])"),
        ct::wavy_sheet(6, 0.03), dir, true);
    const auto area = make_scene(
        reflect_scene(sphere_json(centre, r, intensity / (std::numbers::pi * r * r))),
        ct::wavy_sheet(6, 0.03), dir, false);
    ASSERT_TRUE(point && area);
    ASSERT_TRUE(area->tables.empty());
    const Integrator p = make_integrator(*point, RenderMode::enumerate);
    const Integrator a = make_integrator(*area, RenderMode::enumerate);
    SampleRng rng(11, 0, 0);
    constexpr int n = 400;
    int lit = 0;
    for (const Vec2 uv : {Vec2(0.5, 0.5), Vec2(0.3, 0.6), Vec2(0.62, 0.41), Vec2(0.45, 0.7)}) {
        const Vec3 x = point->scene.receivers[0].quad.point(uv);
        const Spectrum expected = p.caustic_irradiance(0, x, rng, nullptr);
        Spectrum sum(0.0), sum2(0.0);
        for (int k = 0; k < n; ++k) {
            const Spectrum v = a.caustic_irradiance(0, x, rng, nullptr);
            sum += v;
            sum2 += v * v;
        }
        const Spectrum mean = sum / double(n);
        const Spectrum var = (sum2 / double(n) - mean * mean) / double(n - 1);
        lit += expected[0] > 0.0;
        for (int c = 0; c < 3; ++c) {
            if (!(expected[c] > 0.0)) {
                EXPECT_EQ(mean[c], 0.0);
                continue;
            }
            ASSERT_GT(var[c], 0.0);
            EXPECT_LT(std::abs(mean[c] - expected[c]) / std::sqrt(var[c]), 4.5)
                << "uv " << uv.x << " " << uv.y << " ch " << c << ": " << mean[c] << " vs "
                << expected[c];
        }
    }
    EXPECT_GE(lit, 3);
}

RenderSettings iid_settings(int spp, std::uint64_t seed) {
    RenderSettings s;
    s.spp = spp;
    s.seed = seed;
    s.threads = 2;
    s.stratified_cells = false;
    s.progress = false;
    return s;
}

std::vector<Spectrum> pixels(const image::Image& im) {
    std::vector<Spectrum> out;
    for (std::size_t k = 0; k + 2 < im.rgb.size(); k += 3)
        out.emplace_back(im.rgb[k], im.rgb[k + 1], im.rgb[k + 2]);
    return out;
}

// Enumerate maps (table-free area estimate) against the light tracer's photon maps.
void check_maps_agree(const testing::TestScene& s, const char* label) {
    ASSERT_TRUE(s.tables.empty());
    const Integrator enumerate = make_integrator(s, RenderMode::enumerate);
    const Integrator plain = make_integrator(s, RenderMode::lighttrace);
    auto lt = LightTracer::create(s.scene, *s.embree, covered_chains(s.scene));
    ASSERT_TRUE(lt) << lt.error().message;
    ASSERT_EQ(lt->light_count(), 1u);
    ASSERT_TRUE(lt->emits(0));
    auto e = render_irradiance_maps(s.scene, enumerate, nullptr, iid_settings(48, 2));
    RenderSettings lts = iid_settings(48, 3);
    lts.photons_per_pass = 200'000;
    auto l = render_irradiance_maps(s.scene, plain, &*lt, lts);
    ASSERT_TRUE(e && l);
    std::printf("[%s] enumerate: %.1f tuples solved per lookup; lighttrace: %llu of %llu "
                "photons landed\n",
                label,
                static_cast<double>(e->integrator.tuples_solved) /
                    static_cast<double>(e->integrator.lookups),
                static_cast<unsigned long long>(l->light.landed),
                static_cast<unsigned long long>(l->light.emitted));
    const auto pa = pixels(e->films[0].mean), pb = pixels(l->films[0].mean);
    const auto va = pixels(e->films[0].variance), vb = pixels(l->films[0].variance);
    std::vector<Spectrum> diff, var, zero(pa.size(), Spectrum(0.0));
    int lit = 0;
    for (std::size_t k = 0; k < pa.size(); ++k) {
        diff.push_back(pa[k] - pb[k]);
        var.push_back(va[k] + vb[k]);
        lit += pb[k][0] > 0.0;
    }
    EXPECT_GT(lit, static_cast<int>(pa.size() / 4)) << label << ": too few lit cells";
    ts::expect_z_match(diff, var, zero, std::string(label) + " enumerate vs lighttrace");
}

TEST(AreaCaustics, QuadLightGoldSheetMapsAgreeWithLightTracer) {
    testing::TempDir dir;
    const auto s = make_scene(
        reflect_scene(R"([{"type": "quad", "origin": [0, 1, -0.1], "edge_u": [0.4, 0, 0],
                           "edge_v": [0, 0, 0.4], "radiance": [20, 40, 60]}])"),
        ct::wavy_sheet(6, 0.03), dir, false);
    ASSERT_TRUE(s);
    ASSERT_EQ(s->scene.area_lights[0].quad.normal(), Vec3(0, -1, 0));
    check_maps_agree(*s, "R quad");
}

TEST(AreaCaustics, SphereLightGlassMapsAgreeWithLightTracer) {
    testing::TempDir dir;
    const auto s = make_scene(refract_scene(sphere_json(Vec3(0.2, 2.0, 0.1), 0.2,
                                                        Vec3(50, 100, 150))),
                              ct::wavy_sheet(6, 0.03, 1.0, Vec3(0, 1, 0)), dir, false);
    ASSERT_TRUE(s);
    check_maps_agree(*s, "T sphere");
}

TEST(AreaCaustics, BoundedModeUsesTheSameTableFreeEstimate) {
    // No area-light bounds exist: bounded mode must not use point-light tables for an
    // area light. It renders the area caustic with the same P = 1 estimate: bitwise equal
    // to enumerate for the same random numbers, also next to a point light with tables.
    testing::TempDir dir;
    const auto s = make_scene(
        reflect_scene(R"([{"type": "sphere", "center": [0.2, 1, 0.1], "radius": 0.05,
                           "radiance": [5, 5, 5]}])"),
        ct::wavy_sheet(6, 0.03), dir, false);
    ASSERT_TRUE(s);
    const Integrator b = make_integrator(*s, RenderMode::bounded);
    const Integrator e = make_integrator(*s, RenderMode::enumerate);
    int lit = 0;
    for (int k = 0; k < 50; ++k) {
        const Vec3 x = s->scene.receivers[0].quad.point(0.3 + 0.008 * k, 0.6 - 0.005 * k);
        SampleRng r1(3, k, 0), r2(3, k, 0);
        const Spectrum vb = b.caustic_irradiance(0, x, r1, nullptr);
        const Spectrum ve = e.caustic_irradiance(0, x, r2, nullptr);
        EXPECT_EQ(vb, ve);
        lit += vb[0] > 0.0;
    }
    EXPECT_GT(lit, 10);
}

TEST(AreaCaustics, LightsTouchingTheCasterGiveFiniteValues) {
    // A sphere resting on a flat gold mirror (touching it at one point) and a quad light
    // lying in the mirror's plane, overlapping it: every estimate stays finite and >= 0.
    testing::TempDir dir;
    const auto s = make_scene(
        reflect_scene(R"([{"type": "sphere", "center": [0.1, 0.05, 0.2], "radius": 0.05,
                           "radiance": [5, 5, 5]},
                          {"type": "quad", "origin": [-0.3, 0, -0.3], "edge_u": [0, 0, 0.6],
                           "edge_v": [0.6, 0, 0], "radiance": [5, 5, 5]}])"),
        ct::square_mirror(Vec3(0.0), 1.0), dir, false);
    ASSERT_TRUE(s);
    ASSERT_NEAR(s->scene.area_lights[1].quad.normal().y, 1.0, 1e-15);
    const Integrator e = make_integrator(*s, RenderMode::enumerate);
    IntegratorStats stats;
    int lit = 0;
    for (int k = 0; k < 400; ++k) {
        SampleRng rng(5, k, 0);
        const Vec3 x = s->scene.receivers[0].quad.point(rng.uniform(), rng.uniform());
        const Spectrum v = e.caustic_irradiance(0, x, rng, &stats);
        for (int c = 0; c < 3; ++c)
            ASSERT_TRUE(std::isfinite(v[c]) && v[c] >= 0.0) << k << " " << v[c];
        lit += v[0] > 0.0;
    }
    EXPECT_GT(lit, 50);
    auto lt = LightTracer::create(s->scene, *s->embree, covered_chains(s->scene));
    ASSERT_TRUE(lt) << lt.error().message;
    int landed = 0;
    for (std::size_t light = 0; light < 2; ++light) {
        SampleRng rng(6, light, 0);
        for (int k = 0; k < 20000; ++k)
            if (const auto hit = lt->trace_photon(light, 20000, rng, nullptr)) {
                ++landed;
                for (int c = 0; c < 3; ++c)
                    ASSERT_TRUE(std::isfinite(hit->flux[c]) && hit->flux[c] >= 0.0);
            }
    }
    EXPECT_GT(landed, 1000);
}

}  // namespace
}  // namespace caustics::render

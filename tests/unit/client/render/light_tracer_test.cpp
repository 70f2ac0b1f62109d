// SPDX-License-Identifier: Apache-2.0
// Light tracer against closed forms: a flat gold mirror (E = F I cos / R^2 with the
// mirrored light, per channel), a flat water surface (refracted flux, (1 - F) and no
// eta^2), the camera splat weight (a uniformly lit Lambertian floor reads albedo / pi E),
// the emission cone, receiver sides, and the chain coverage rules.
#include "client/render/light_tracer.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "common/bounds/table_compute.h"
#include "tests/unit/client/render/render_test_scenes.h"

namespace caustics::render {
namespace {

using testing_scenes::CellStats;
using testing_scenes::gauss_cell_mean;
using testing_scenes::load_scene_text;
using testing_scenes::mirror_scene;
using testing_scenes::trace_cells;

TEST(LightTracer, FlatMirrorMatchesMirroredLightPerChannel) {
    const scene::Scene sc = load_scene_text(mirror_scene(true, false, "\"auto\""));
    auto embree = EmbreeScene::build(sc);
    ASSERT_TRUE(embree) << embree.error().message;
    auto lt = LightTracer::create(sc, *embree, covered_chains(sc));
    ASSERT_TRUE(lt) << lt.error().message;
    // The light is inside the mirror's bounding sphere: photons go everywhere.
    EXPECT_EQ(lt->cone(0).solid_angle, 4.0 * std::numbers::pi);
    const CellStats cells = trace_cells(*lt, sc, 4'000'000, 11);
    // Mirrored light L' = (0.9, 0.9, 0.2): E(x) = F(cos) I cos / R^2 with R = |x - L'|,
    // cos = 0.9 / R at both the floor and the mirror (horizontal, parallel).
    const Vec3 mirrored(0.9, 0.9, 0.2), intensity(5, 4, 3);
    const scene::Material& gold = sc.materials[0];
    const auto irradiance = [&](const Vec3& x) {
        const double r = glm::length(x - mirrored), cos = 0.9 / r;
        return fresnel_conductor(cos, gold.eta, gold.k) * intensity * (cos / (r * r));
    };
    testing_scenes::expect_cells_match(cells, sc.receivers[0].quad, irradiance);
}

TEST(LightTracer, FlatWaterSurfaceTransmitsFluxWithoutEtaSquared) {
    // Water y = 1 (normal +y, ior 1.33), light at height h = 0.6 above it, floor at depth
    // D = 1 below it. With theta_i the incidence and theta_t the refraction angle,
    // sin(theta_t) = sin(theta_i) / n, the ray lands at radius
    //   rho(theta_i) = h tan(theta_i) + D tan(theta_t)
    // from the light's foot, and flux conservation dPhi = (1 - F) I dw gives
    //   E(rho) = (1 - F(theta_i)) I sin(theta_i) / (rho drho/dtheta_i),
    //   drho/dtheta_i = h / cos^2(theta_i) + D cos(theta_i) / (n cos^3(theta_t)).
    const scene::Scene sc = load_scene_text(R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.2, 1.6, -0.1], "intensity": [7, 7, 7]}],
  "materials": {
    "water": {"type": "dielectric", "ior": 1.33},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"quad": {"origin": [-4, 1, 4], "edge_u": [8, 0, 0], "edge_v": [0, 0, -8]},
     "material": "water"},
    {"quad": {"origin": [-1, 0, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8}
})");
    auto embree = EmbreeScene::build(sc);
    ASSERT_TRUE(embree) << embree.error().message;
    const auto covered = covered_chains(sc);
    ASSERT_EQ(covered.size(), 1u);
    EXPECT_EQ(covered[0].chain, scene::Chain::T);
    auto lt = LightTracer::create(sc, *embree, covered);
    ASSERT_TRUE(lt) << lt.error().message;
    const CellStats cells = trace_cells(*lt, sc, 3'000'000, 12);
    const double h = 0.6, depth = 1.0, n = 1.33;
    const auto rho_of = [&](double ti) {
        const double tt = std::asin(std::sin(ti) / n);
        return h * std::tan(ti) + depth * std::tan(tt);
    };
    const auto irradiance = [&](const Vec3& x) {
        const double rho = std::hypot(x.x - 0.2, x.z + 0.1);
        double lo = 0.0, hi = 0.5 * std::numbers::pi - 1e-9;  // rho is increasing
        for (int it = 0; it < 200; ++it) {
            const double mid = 0.5 * (lo + hi);
            (rho_of(mid) < rho ? lo : hi) = mid;
        }
        const double ti = 0.5 * (lo + hi), tt = std::asin(std::sin(ti) / n);
        const double ci = std::cos(ti), ct = std::cos(tt);
        const double drho = h / (ci * ci) + depth * ci / (n * ct * ct * ct);
        const double f = fresnel_dielectric(ci, n);
        return Spectrum((1.0 - f) * 7.0 * std::sin(ti) / (rho * drho));
    };
    testing_scenes::expect_cells_match(cells, sc.receivers[0].quad, irradiance);
}

TEST(LightTracer, ReceiverBackSideGetsNothingUnlessTwoSided) {
    for (bool two_sided : {false, true}) {
        const scene::Scene sc = load_scene_text(mirror_scene(false, two_sided, "\"auto\""));
        auto embree = EmbreeScene::build(sc);
        ASSERT_TRUE(embree);
        auto lt = LightTracer::create(sc, *embree, covered_chains(sc));
        ASSERT_TRUE(lt);
        LightTraceStats stats;
        SampleRng rng(3, 0, 0);
        for (int k = 0; k < 20000; ++k)
            (void)lt->trace_photon(0, 20000, rng, &stats);
        if (two_sided)
            EXPECT_GT(stats.landed, 200u);  // about 3% of the photons
        else
            EXPECT_EQ(stats.landed, 0u);
    }
}

TEST(LightTracer, UncoveredChainCarriesNothing) {
    // Only T is asked for, and the scene has no dielectric: nothing is covered.
    const scene::Scene sc = load_scene_text(mirror_scene(true, false, "[\"T\"]"));
    EXPECT_TRUE(covered_chains(sc).empty());
    auto embree = EmbreeScene::build(sc);
    ASSERT_TRUE(embree);
    auto lt = LightTracer::create(sc, *embree, covered_chains(sc));
    ASSERT_TRUE(lt);
    EXPECT_EQ(lt->cone(0).solid_angle, 0.0);
    SampleRng rng(3, 0, 0);
    LightTraceStats stats;
    EXPECT_FALSE(lt->trace_photon(0, 100, rng, &stats));
    EXPECT_EQ(stats.emitted, 0u);
    // A covered chain naming a receiver the scene lacks is an error.
    auto bad = LightTracer::create(sc, *embree, {CoveredChain{scene::Chain::R, 0, 5, {0}}});
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("receiver 5"), std::string::npos);
}

TEST(LightTracer, ConeContainsEverySpecularPointAndHasTheCapSolidAngle) {
    // A small tilted mirror far from the light: the cone is a proper cap.
    const scene::Scene sc = load_scene_text(R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [4, 3, -2], "intensity": [1, 1, 1]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"quad": {"origin": [-0.5, 1, -0.3], "edge_u": [1, 0.2, 0], "edge_v": [0, 0.3, 0.6]},
     "material": "gold"},
    {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}
  ]
})");
    auto embree = EmbreeScene::build(sc);
    ASSERT_TRUE(embree);
    auto lt = LightTracer::create(sc, *embree, covered_chains(sc));
    ASSERT_TRUE(lt);
    const EmissionCone& cone = lt->cone(0);
    ASSERT_GT(cone.cos_max, 0.9);
    EXPECT_NEAR(cone.solid_angle, 2.0 * std::numbers::pi * (1.0 - cone.cos_max), 1e-12);
    const geometry::Mesh& mirror = sc.mesh_of(0);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int k = 0; k < 2000; ++k) {
        double a = unit(rng), b = unit(rng);
        if (a + b > 1.0) {
            a = 1.0 - a;
            b = 1.0 - b;
        }
        const geometry::Triangle t = mirror.triangle(static_cast<std::size_t>(k % 2));
        const Vec3 p = t.p0 + a * t.e1 + b * t.e2;
        const Vec3 d = glm::normalize(p - sc.lights[0].position);
        EXPECT_GE(glm::dot(d, cone.axis), cone.cos_max);
    }
}

TEST(LightTracer, SplatOfUniformIrradianceReadsAlbedoOverPi) {
    // A floor lit with uniform irradiance E = 1 (synthetic photons, uniform positions,
    // flux E A / N each) looks like radiance albedo / pi * E in every pixel it covers.
    const scene::Scene sc = load_scene_text(R"({
  "format": "caustics-scene/1",
  "camera": {"eye": [0.1, 3, -0.2], "target": [0, 0, 0], "up": [0, 0, -1], "fov_deg": 40,
             "width": 16, "height": 12},
  "lights": [{"type": "point", "position": [0, 5, 0], "intensity": [1, 1, 1]}],
  "materials": {"floor": {"type": "diffuse", "albedo": [0.6, 0.5, 0.4]}},
  "objects": [
    {"quad": {"origin": [-2, 0, 2], "edge_u": [4, 0, 0], "edge_v": [0, 0, -4]},
     "material": "floor", "receiver": true}
  ]
})");
    auto embree = EmbreeScene::build(sc);
    ASSERT_TRUE(embree);
    auto lt = LightTracer::create(sc, *embree, {});
    ASSERT_TRUE(lt);
    auto camera = Camera::create(sc.camera);
    ASSERT_TRUE(camera);
    const int w = camera->width(), hgt = camera->height();
    const std::uint64_t photons = 3'000'000;
    const double area = sc.receivers[0].quad.area();
    std::vector<Spectrum> sum(static_cast<std::size_t>(w * hgt), Spectrum(0.0));
    std::vector<Spectrum> sum2 = sum;
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (std::uint64_t k = 0; k < photons; ++k) {
        PhotonHit hit;
        hit.point = sc.receivers[0].quad.point(unit(rng), unit(rng));
        hit.direction = glm::normalize(Vec3(unit(rng) - 0.5, -1.0, unit(rng) - 0.5));
        hit.flux = Spectrum(area / static_cast<double>(photons));
        const auto s = lt->splat(hit, *camera);
        if (!s)
            continue;
        const auto p = static_cast<std::size_t>(s->y * w + s->x);
        sum[p] += s->value;
        sum2[p] += s->value * s->value;
    }
    const Spectrum expected = sc.materials[0].albedo / std::numbers::pi;
    for (std::size_t p = 0; p < sum.size(); ++p)
        for (int c = 0; c < 3; ++c) {
            const double n = static_cast<double>(photons);
            const double var = sum2[p][c] - sum[p][c] * sum[p][c] / n;
            const double z = (sum[p][c] - expected[c]) / std::sqrt(var);
            // 576 tests: |z| < 4.5 has a family-wise false alarm rate below 0.4%.
            EXPECT_LT(std::abs(z), 4.5) << "pixel " << p << " channel " << c << ": "
                                        << sum[p][c] << " vs " << expected[c];
        }
    // The eye behind the receiver side the photon came from: no splat.
    PhotonHit below;
    below.point = Vec3(0.0);
    below.direction = Vec3(0.0, 1.0, 0.0);
    below.flux = Spectrum(1.0);
    EXPECT_FALSE(lt->splat(below, *camera));
}

TEST(LightTracer, SceneCoverageEqualsComputedTables) {
    // Two lights, two receivers, a conductor and a dielectric: every (chain, light,
    // receiver) compute_tables produces, with the same objects, and nothing else.
    const scene::Scene sc = load_scene_text(R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0, 3, 0], "intensity": [1, 1, 1]},
             {"type": "point", "position": [1, 4, 1], "intensity": [2, 2, 2]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
    "water": {"type": "dielectric", "ior": 1.33},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"quad": {"origin": [-0.5, 1, 0.5], "edge_u": [1, 0, 0], "edge_v": [0, 0, -1]},
     "material": "water"},
    {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true},
    {"quad": {"origin": [1, 2, 1], "edge_u": [0, 0, -1], "edge_v": [1, 0, 0]},
     "material": "gold"},
    {"quad": {"origin": [-3, 0, 3], "edge_u": [0, 3, 0], "edge_v": [6, 0, 0]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 4}
})");
    bounds::ComputeOptions options;
    options.threads = 1;
    options.progress = false;
    auto computed = bounds::compute_tables(sc, options);
    ASSERT_TRUE(computed) << computed.error().message;
    const auto from_tables = covered_chains(computed->tables);
    const auto from_scene = covered_chains(sc);
    // {R, T} x 2 lights x 2 receivers, then the two-bounce chains (the gold and the water
    // quads see each other: RT and TR), which have no tables yet but are light-traced.
    ASSERT_EQ(from_tables.size(), 8u);
    ASSERT_EQ(from_scene.size(), 16u);
    const std::vector<CoveredChain> one_bounce(from_scene.begin(), from_scene.begin() + 8);
    EXPECT_EQ(from_tables, one_bounce);
    for (std::size_t k = 8; k < 16; ++k) {
        EXPECT_EQ(from_scene[k].chain, k < 12 ? scene::Chain::RT : scene::Chain::TR) << k;
        EXPECT_EQ(from_scene[k].objects, (std::vector<std::uint32_t>{0, 2})) << k;
        EXPECT_EQ(from_scene[k].light, (k / 2) % 2) << k;
        EXPECT_EQ(from_scene[k].receiver, k % 2) << k;
    }
    EXPECT_EQ(computed->skipped.size(), 2u);  // RT, TR: not computed yet
}

}  // namespace
}  // namespace caustics::render

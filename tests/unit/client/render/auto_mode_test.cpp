// SPDX-License-Identifier: Apache-2.0
// `--mode auto` (issue 11): the MIS weights of the two techniques of one path sum to 1
// (photon side against the camera side of the same path, found by the exact solver);
// auto's image (RGB and caustic AOV) equals enumerate's and the light tracer's (z-tests
// over independent runs, R and T); behind a specular vertex auto is bounded alone.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "client/render/mis_weights.h"
#include "client/render/photon_budget.h"
#include "client/render/renderer.h"
#include "tests/support/procedural_meshes.h"
#include "tests/unit/client/render/auto_mode_fixture.h"
#include "tests/unit/client/render/render_test_scenes.h"

namespace caustics::render {
namespace {

namespace ct = caustics::testing;
namespace ts = testing_scenes;
using testing::AutoFixture;
using testing::expect_layers_agree;
using testing::Layers;
using testing::over_runs;
using testing::settings_of;
using testing::k_auto_reflect_scene;
using testing::k_auto_refract_scene;

TEST(MisWeight, TwoTechniquesSumToOneAndLimitsAreKept) {
    std::mt19937_64 gen(5);
    std::uniform_real_distribution<double> log10(-30.0, 30.0);
    for (int k = 0; k < 10000; ++k) {
        const double a = std::pow(10.0, log10(gen)), b = std::pow(10.0, log10(gen));
        for (MisHeuristic h : {MisHeuristic::balance, MisHeuristic::power})
            EXPECT_NEAR(mis_weight(a, b, h) + mis_weight(b, a, h), 1.0, 1e-15);
        EXPECT_NEAR(mis_weight(a, b, MisHeuristic::balance), a / (a + b), 1e-15);
    }
    EXPECT_NEAR(mis_weight(3.0, 1.0, MisHeuristic::power), 0.9, 1e-15);
    EXPECT_EQ(mis_weight(0.0, 0.0, MisHeuristic::balance), 1.0);  // alone
    EXPECT_EQ(mis_weight(2.0, 0.0, MisHeuristic::power), 1.0);
    EXPECT_EQ(mis_weight(0.0, 2.0, MisHeuristic::balance), 0.0);
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(mis_weight(inf, 1e300, MisHeuristic::balance), 1.0);
    EXPECT_EQ(mis_weight(1e300, inf, MisHeuristic::power), 0.0);
}

// Photons that splat: w_L (photon side) + w_B (camera side, the solver's path through
// the same triangle to the same point) = 1, and both techniques carry real weight.
void check_weights_sum_to_one(const AutoFixture& f, solve::Event event, const char* label) {
    // N where the two densities balance (photon_budget.h), so that the weights mix.
    const PilotView pilot =
        pilot_view(f.s->scene, *f.s->embree, *f.camera, covered_chains(f.s->tables));
    const auto n = static_cast<std::uint64_t>(
        balanced_photon_count(pilot, f.gamma, f.tracer->cone(0).solid_angle));
    std::printf("[%s] %zu of %zu pixels see the receiver; N = %llu\n", label, pilot.seen,
                pilot.pixels, static_cast<unsigned long long>(n));
    for (MisHeuristic h : {MisHeuristic::balance, MisHeuristic::power}) {
        const Integrator autom = f.integrator(RenderMode::automatic, n, h);
        SampleRng rng(11, 0, 0);
        int checked = 0, mixed = 0;
        for (std::uint64_t k = 0; k < 40000; ++k) {  // paths of 40000 photons, weighted as N
            const auto hit = f.tracer->trace_photon(0, n, rng, nullptr);
            if (!hit || !f.tracer->splat(*hit, *f.camera))
                continue;
            const double w_l = autom.photon_weight(*hit);
            const geometry::Mesh& mesh = f.s->scene.mesh_of(hit->first_object);
            const auto tri = bounds::specular_triangle_of(mesh, hit->first_triangle);
            const Vec3 n_r = f.s->scene.receivers[0].quad.normal();
            solve::SolveOptions opt;
            opt.receiver_normal = n_r;
            const double ior = f.s->scene.material_of(hit->first_object).ior;
            const auto paths = solve::solve_paths(tri, f.s->scene.lights[0].position,
                                                  hit->point, event, ior, opt);
            const Vec2 b = hit->first_barycentric;
            const Vec3 x1 = mesh.position(hit->first_triangle, 0) * (1.0 - b.x - b.y) +
                            mesh.position(hit->first_triangle, 1) * b.x +
                            mesh.position(hit->first_triangle, 2) * b.y;
            const solve::SpecularPath* same = nullptr;
            for (const solve::SpecularPath& p : paths)
                if (glm::length(p.x1 - x1) < 1e-6)
                    same = &p;
            ASSERT_NE(same, nullptr) << label << ": photon " << k << " has no solver path";
            const double branch =
                event == solve::Event::reflection
                    ? 1.0
                    : 1.0 - fresnel_dielectric(std::fabs(glm::dot(same->incident,
                                                                  same->shading_normal)),
                                               1.0 / same->eta);
            const double w_b = autom.bounded_weight(0, 0, hit->first_object,
                                                    hit->first_triangle, hit->point,
                                                    same->irradiance, branch);
            EXPECT_NEAR(w_l + w_b, 1.0, 1e-6) << label << ": photon " << k;
            ++checked;
            mixed += w_l > 0.02 && w_l < 0.98;
        }
        std::printf("[%s] %d paths checked, %d with both weights in (0.02, 0.98)\n", label,
                    checked, mixed);
        EXPECT_GT(checked, 500) << label;
        EXPECT_GT(mixed, checked / (h == MisHeuristic::balance ? 4 : 10))
            << label << ": the weights hardly mix";
    }
}

TEST(AutoModeWeights, OnePathSumsToOneReflection) {
    const AutoFixture f(k_auto_reflect_scene, ct::wavy_sheet(6, 0.03));
    check_weights_sum_to_one(f, solve::Event::reflection, "R");
}

TEST(AutoModeWeights, OnePathSumsToOneRefraction) {
    const AutoFixture f(k_auto_refract_scene, ct::wavy_sheet(4, 0.03, 1.0, Vec3(0.0, 1.0, 0.0)));
    check_weights_sum_to_one(f, solve::Event::refraction, "T");
}

void check_auto_unbiased(const AutoFixture& f, const char* label) {
    constexpr std::uint64_t photons = 3000;
    constexpr int runs = 24, spp = 8;
    const Integrator autom = f.integrator(RenderMode::automatic, photons);
    const Integrator enumerate = f.integrator(RenderMode::enumerate, 0);
    const Integrator plain = f.integrator(RenderMode::lighttrace, 0);
    const Layers la = over_runs(runs, 100, [&](std::uint64_t seed) {
        return *render_image(*f.camera, autom, &*f.tracer, settings_of(spp, seed, photons));
    });
    const Layers le = over_runs(runs, 200, [&](std::uint64_t seed) {
        return *render_image(*f.camera, enumerate, nullptr, settings_of(spp, seed, 0));
    });
    const Layers ll = over_runs(runs, 300, [&](std::uint64_t seed) {
        return *render_image(*f.camera, plain, &*f.tracer, settings_of(spp, seed, 20000));
    });
    expect_layers_agree(la, le, std::string(label) + " auto vs enumerate", true);
    // The light tracer's RGB lacks what is seen through the sheet: the caustic AOV (and
    // the RGB where the camera sees no specular surface: the T scene).
    expect_layers_agree(la, ll, std::string(label) + " auto vs lighttrace",
                        std::string(label) == "T");
}

TEST(AutoModeImage, EqualsEnumerateAndLightTracerReflection) {
    const AutoFixture f(k_auto_reflect_scene, ct::wavy_sheet(6, 0.03));
    check_auto_unbiased(f, "R");
}

TEST(AutoModeImage, EqualsEnumerateAndLightTracerRefraction) {
    const AutoFixture f(k_auto_refract_scene, ct::wavy_sheet(4, 0.03, 1.0, Vec3(0.0, 1.0, 0.0)));
    check_auto_unbiased(f, "T");
}

// The R scene with a small quad light beside the point light. Area lights have no bounds,
// so auto mode splits them (MisOptions::area_photons): photons for the directly seen
// ceiling, the camera side behind the sheet. Each part alone would miss light: dropping
// either side fails the comparison with enumerate.
TEST(AutoModeImage, AreaLightSplitEqualsEnumerate) {
    std::string json = k_auto_reflect_scene;
    const std::string point = R"("intensity": [10, 20, 30]})";
    const std::size_t at = json.find(point);
    ASSERT_NE(at, std::string::npos);
    json.insert(at + point.size(),
                R"(, {"type": "quad", "origin": [-0.3, 1.2, -0.1], "edge_u": [0.2, 0, 0],
                      "edge_v": [0, 0, 0.2], "radiance": [300, 200, 100]})");
    const AutoFixture f(json.c_str(), ct::wavy_sheet(6, 0.03));
    ASSERT_EQ(f.s->scene.area_lights.size(), 1u);
    ASSERT_EQ(f.tracer->light_count(), 2u);
    ASSERT_TRUE(f.tracer->emits(1));
    constexpr std::uint64_t photons = 3000;
    constexpr int runs = 24, spp = 8;
    const Integrator autom = f.integrator(RenderMode::automatic, photons);
    const Integrator enumerate = f.integrator(RenderMode::enumerate, 0);
    const Layers la = over_runs(runs, 400, [&](std::uint64_t seed) {
        return *render_image(*f.camera, autom, &*f.tracer, settings_of(spp, seed, photons));
    });
    const Layers le = over_runs(runs, 500, [&](std::uint64_t seed) {
        return *render_image(*f.camera, enumerate, nullptr, settings_of(spp, seed, 0));
    });
    expect_layers_agree(la, le, "R + quad light: auto vs enumerate", true);
}

}  // namespace
}  // namespace caustics::render

// SPDX-License-Identifier: Apache-2.0
// `--mode auto` with two-bounce tables (issue 12): the photon side's weight of a
// two-event photon and the camera side's weight of the same path (the pair's solver path
// through the same x1) sum to 1, with both techniques carrying weight; auto's image
// (RGB and caustic AOV) equals enumerate's and the light tracer's caustic (z-tests over
// independent runs) on the TT slab and the RR mirrors. A two-event photon kept at weight
// 1 (the rule before two-bounce tables) would count its path twice and fail both.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <glm/geometric.hpp>

#include "client/render/bsdf.h"
#include "client/render/photon_budget.h"
#include "common/solve/two_vertex_solve.h"
#include "tests/unit/client/render/auto_mode_fixture.h"
#include "tests/unit/client/render/two_bounce_scenes.h"

namespace caustics::render {
namespace {

namespace ct = caustics::testing;
using testing::AutoFixture;
using testing::expect_layers_agree;
using testing::Layers;
using testing::over_runs;
using testing::settings_of;

// The light tracer's branch probability of one vertex, from the path's own directions:
// 1 at a conductor, 1 - F at a refraction (entering when the light comes from the
// shading-normal side).
double branch_of(const scene::Material& m, const Vec3& incident, const Vec3& normal) {
    if (m.type == scene::MaterialType::conductor)
        return 1.0;
    const double c = -glm::dot(incident, normal);
    return 1.0 - fresnel_dielectric(std::fabs(c), c > 0.0 ? m.ior : 1.0 / m.ior);
}

Vec3 on_triangle(const geometry::Mesh& mesh, std::uint32_t t, const Vec2& b) {
    return mesh.position(t, 0) * (1.0 - b.x - b.y) + mesh.position(t, 1) * b.x +
           mesh.position(t, 2) * b.y;
}

void check_weights_sum_to_one(const AutoFixture& f, const char* label) {
    const PilotView pilot =
        pilot_view(f.s->scene, *f.s->embree, *f.camera, covered_chains(f.s->tables));
    const auto n = static_cast<std::uint64_t>(
        balanced_photon_count(pilot, f.gamma, f.tracer->cone(0).solid_angle));
    std::printf("[%s] %zu of %zu pixels see the receiver; N = %llu\n", label, pilot.seen,
                pilot.pixels, static_cast<unsigned long long>(n));
    const Integrator autom = f.integrator(RenderMode::automatic, n);
    const scene::Scene& sc = f.s->scene;
    const scene::Chain chain = f.s->tables.at(0).chain();
    const geometry::Receiver& quad = sc.receivers[0].quad;
    SampleRng rng(11, 0, 0);
    int checked = 0, mixed = 0;
    for (std::uint64_t k = 0; k < 100000 && checked < 2000; ++k) {
        const auto hit = f.tracer->trace_photon(0, n, rng, nullptr);
        if (!hit || !f.tracer->splat(*hit, *f.camera))
            continue;
        ASSERT_EQ(hit->events, 2u);
        const double w_l = autom.photon_weight(*hit);
        const scene::Material& m1 = sc.material_of(hit->first_object);
        const scene::Material& m2 = sc.material_of(hit->second_object);
        const geometry::Mesh& mesh1 = sc.mesh_of(hit->first_object);
        const solve::ChainVertex first{
            bounds::specular_triangle_of(mesh1, hit->first_triangle),
            m1.type == scene::MaterialType::conductor ? solve::Event::reflection
                                                      : solve::Event::refraction,
            m1.ior};
        const solve::ChainVertex second{
            bounds::specular_triangle_of(sc.mesh_of(hit->second_object), hit->second_triangle),
            m2.type == scene::MaterialType::conductor ? solve::Event::reflection
                                                      : solve::Event::refraction,
            m2.ior};
        const Vec2 uv = quad.uv_of(hit->point);
        const auto solved = solve::solve_two_vertex_paths(first, second, sc.lights[0].position,
                                                          quad, uv.x, uv.y, {});
        const Vec3 x1 = on_triangle(mesh1, hit->first_triangle, hit->first_barycentric);
        const solve::TwoVertexPath* same = nullptr;
        for (const auto& p : solved.paths)
            if (glm::length(p.x1 - x1) < 1e-6)
                same = &p;
        ASSERT_NE(same, nullptr) << label << ": photon " << k << " has no solver path";
        const Vec3 d0 = glm::normalize(same->x1 - sc.lights[0].position);
        const Vec3 d1 = glm::normalize(same->x2 - same->x1);
        const Vec3 n1 = glm::normalize(first.tri.n0 + same->u1 * first.tri.dn1 + same->v1 * first.tri.dn2);
        const Vec3 n2 = glm::normalize(second.tri.n0 + same->u2 * second.tri.dn1 + same->v2 * second.tri.dn2);
        const double branch = branch_of(m1, d0, n1) * branch_of(m2, d1, n2);
        const TupleVertex vertices[2] = {{hit->first_object, hit->first_triangle},
                                         {hit->second_object, hit->second_triangle}};
        const double w_b = autom.bounded_weight(0, 0, chain, vertices, hit->point,
                                                same->irradiance, branch);
        EXPECT_NEAR(w_l + w_b, 1.0, 1e-6) << label << ": photon " << k;
        ++checked;
        mixed += w_l > 0.02 && w_l < 0.98;
    }
    std::printf("[%s] %d paths checked, %d with both weights in (0.02, 0.98)\n", label,
                checked, mixed);
    EXPECT_GT(checked, 300) << label;
    EXPECT_GT(mixed, checked / 10) << label << ": the weights hardly mix";
}

void check_auto_unbiased(const AutoFixture& f, const char* label) {
    constexpr std::uint64_t photons = 3000;
    constexpr int runs = 16, spp = 8;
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
    for (const Layers* l : {&la, &le, &ll})
        for (const Spectrum& p : l->rgb)
            ASSERT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))
                << label << ": a non-finite pixel";
    expect_layers_agree(la, le, std::string(label) + " auto vs enumerate", true);
    // The light tracer lacks what is seen through the glass / in the mirrors: compare
    // the caustic AOV only.
    expect_layers_agree(la, ll, std::string(label) + " auto vs lighttrace", false);
}

TEST(TwoBounceAutoWeights, OnePathSumsToOneTT) {
    const AutoFixture f(testing::k_slab_scene, testing::wavy_slab(3, 0.05, 0.8, 0.8, 1.0),
                        "slab.obj");
    check_weights_sum_to_one(f, "TT");
}

TEST(TwoBounceAutoWeights, OnePathSumsToOneRR) {
    const AutoFixture f(testing::k_mirrors_scene, ct::wavy_sheet(3, 0.03));
    check_weights_sum_to_one(f, "RR");
}

TEST(TwoBounceAutoImage, SlabEqualsEnumerateAndLightTracer) {
    const AutoFixture f(testing::k_slab_scene, testing::wavy_slab(3, 0.05, 0.8, 0.8, 1.0),
                        "slab.obj");
    check_auto_unbiased(f, "TT");
}

TEST(TwoBounceAutoImage, MirrorsEqualEnumerateAndLightTracer) {
    const AutoFixture f(testing::k_mirrors_scene, ct::wavy_sheet(3, 0.03));
    check_auto_unbiased(f, "RR");
}

}  // namespace
}  // namespace caustics::render

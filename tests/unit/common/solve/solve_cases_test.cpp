// SPDX-License-Identifier: Apache-2.0
// solve_paths: no false positives (off-caustic points, total internal reflection, light
// behind), agreement with the oracle's path counts, and forward-traced paths on plane1k
// found again (the throughput of that loop is tests/bench/solve_throughput_bench.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "common/scene/obj_loader.h"
#include "common/solve/specular_solve.h"
#include "tests/support/forward_oracle.h"
#include "tests/support/path_sampler.h"
#include "tests/support/procedural_meshes.h"

namespace caustics::solve {
namespace {

namespace ct = caustics::testing;

bounds::SpecularTriangle to_solver(const ct::SpecularTriangle& t) {
    return {t.p[0], t.p[1] - t.p[0], t.p[2] - t.p[0], t.n[0], t.n[1] - t.n[0],
            t.n[2] - t.n[0]};
}

// Points far off every caustic of a gently curved sheet: grazing directions that no
// reflection of a steep incident ray reaches, and points below the sheet.
TEST(SpecularSolveCases, OffCausticPointsHaveNoSolutions) {
    const geometry::Mesh sheet = ct::wavy_sheet(6, 0.12);
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    for (int trial = 0; trial < 200; ++trial) {
        const Vec3 light(uni(rng), 3.0, uni(rng));
        const double a = 3.14159265358979 * uni(rng);
        const Vec3 x2 = trial % 2 == 0 ? Vec3(60.0 * std::cos(a), 0.5, 60.0 * std::sin(a))
                                       : Vec3(uni(rng), -2.0, uni(rng));
        for (std::size_t k = 0; k < sheet.triangle_count(); k += 7) {
            const auto tri = to_solver(ct::specular_triangle(sheet, k));
            EXPECT_TRUE(solve_paths(tri, light, x2, Event::reflection, 1.0).empty());
        }
    }
}

// Random receiver points near the sheet: the solver's count equals the oracle's
// (dense-seed Newton) count, and the solutions coincide.
TEST(SpecularSolveCases, CountsAgreeWithOracle) {
    const geometry::Mesh sheet = ct::wavy_sheet(4, 0.2);
    std::mt19937_64 rng(22);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    ct::OracleSetup setup;
    setup.light = Vec3(0.4, 2.0, -0.3);
    setup.receiver = {Vec3(-2, 0.8, -2), Vec3(4, 0, 0), Vec3(0, 0, 4)};
    std::size_t total = 0;
    for (int trial = 0; trial < 40; ++trial) {
        const Vec2 target(0.25 + 0.5 * uni(rng), 0.25 + 0.5 * uni(rng));
        const Vec3 x2 = setup.receiver.point(target);
        for (std::size_t k = 0; k < sheet.triangle_count(); k += 3) {
            const ct::SpecularTriangle t = ct::specular_triangle(sheet, k);
            const ct::PathSum oracle = ct::sum_of_paths(t, setup, target);
            const auto paths =
                solve_paths(to_solver(t), setup.light, x2, Event::reflection, 1.0);
            ASSERT_EQ(paths.size(), oracle.solutions.size()) << "tri " << k;
            total += paths.size();
            for (std::size_t i = 0; i < paths.size(); ++i) {
                EXPECT_NEAR(paths[i].u, oracle.solutions[i].u, 1e-7);
                EXPECT_NEAR(paths[i].v, oracle.solutions[i].v, 1e-7);
            }
        }
    }
    EXPECT_GT(total, 5u);
}

// Light inside the medium, so far to the side that every incidence angle on the mirror
// exceeds the critical angle: refraction is impossible, whatever x2 above.
TEST(SpecularSolveCases, TotalInternalReflectionGivesNone) {
    const geometry::Mesh flat = ct::square_mirror(Vec3(0.0), 1.0);
    const Vec3 light(-6.0, -0.5, 0.0);
    for (std::size_t k = 0; k < flat.triangle_count(); ++k) {
        const ct::SpecularTriangle t = ct::specular_triangle(flat, k);
        ct::OracleSetup setup;
        setup.light = light;
        setup.event = ct::SpecularEvent::refraction;
        EXPECT_FALSE(ct::extend_one_bounce(t, 1.0 / 3.0, 1.0 / 3.0, setup).has_value());
        for (double x = -2.0; x <= 8.0; x += 0.5) {
            for (double y : {0.05, 0.5, 3.0}) {
                EXPECT_TRUE(solve_paths(to_solver(t), light, Vec3(x, y, 0.3),
                                        Event::refraction, 1.5)
                                .empty());
            }
        }
    }
    // Control: a light below the mirror's interior refracts up to a point above it.
    std::size_t count = 0;
    for (std::size_t k = 0; k < flat.triangle_count(); ++k)
        count += solve_paths(to_solver(ct::specular_triangle(flat, k)),
                             Vec3(0.3, -1.0, 0.2), Vec3(0.5, 2.0, 0.1), Event::refraction,
                             1.5)
                     .size();
    EXPECT_EQ(count, 1u);
}

// A mirror lit from behind (light on the side opposite the shading normal) reflects
// nothing, even to the mirror image of x2 through the plane.
TEST(SpecularSolveCases, LightBehindMirrorGivesNone) {
    const geometry::Mesh flat = ct::square_mirror(Vec3(0.0), 1.0);
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    for (int trial = 0; trial < 100; ++trial) {
        const Vec3 light(uni(rng), -1.0 - uni(rng) * 0.5, uni(rng));
        const double side = trial % 2 == 0 ? -1.0 : 1.0;
        const Vec3 x2(uni(rng), side * (1.5 + uni(rng)), uni(rng));
        for (std::size_t k = 0; k < flat.triangle_count(); ++k)
            EXPECT_TRUE(solve_paths(to_solver(ct::specular_triangle(flat, k)), light, x2,
                                    Event::reflection, 1.0)
                            .empty());
    }
}

// The work cap is reported; a degenerate triangle has no paths.
TEST(SpecularSolveCases, WorkCapAndDegenerateTriangle) {
    const ct::SpecularTriangle t = ct::specular_triangle(ct::folding_mirror(2.0), 0);
    SolveOptions opt;
    opt.max_boxes = 3;
    const Vec3 light(0.0, 20.0, 0.0), x2(0.2, 0.3, 0.0);
    const auto tri = to_solver(t);
    EXPECT_TRUE(solve_paths_with_stats(tri, light, x2, Event::reflection, 1.0, opt)
                    .stats.work_exceeded);
    EXPECT_FALSE(solve_paths_with_stats(to_solver(t), light, x2, Event::reflection, 1.0)
                     .stats.work_exceeded);
    const ct::SpecularTriangle z = ct::specular_triangle(ct::zero_area_triangle(), 0);
    EXPECT_TRUE(solve_paths(to_solver(z), Vec3(0.5, 1.0, 0.0), Vec3(0.5, 1.0, 0.0),
                            Event::reflection, 1.0)
                    .empty());
}

// The Plane scene (light (3, 1, 4), floor y = 0) on the vendored plane1k.obj: receiver
// points traced forward from random triangles of the mesh at (u, v) = (0.3, 0.3). Solving
// every triangle against each point finds that path again on its own triangle, within the
// work cap. Correctness only: the throughput of the same loop is `caustics-solve-throughput`
// (tests/bench/solve_throughput_bench.cpp).
TEST(SpecularSolveCases, Plane1kTracedTargetsAreFound) {
    const std::filesystem::path file =
        std::filesystem::path(CAUSTICS_TEST_MESHES) / "plane1k.obj";
    auto mesh = scene::load_obj(file);
    ASSERT_TRUE(mesh.has_value())
        << "the vendored test mesh " << file << " (tests/data/meshes) is missing or does "
        << "not load: " << mesh.error().message;
    ASSERT_EQ(mesh->triangle_count(), 1194u) << file;
    const Vec3 light(3.0, 1.0, 4.0);
    const geometry::Receiver floor{Vec3(-3, 0, 3), Vec3(6, 0, 0), Vec3(0, 0, -6)};
    std::mt19937_64 rng(24);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<std::pair<std::size_t, Vec3>> targets;  // source triangle, x2
    for (int draws = 0; targets.size() < 20; ++draws) {
        ASSERT_LT(draws, 2000) << "too few forward-traced paths reach the floor";
        const auto k = static_cast<std::size_t>(
            uni(rng) * 0.999 * static_cast<double>(mesh->triangle_count()));
        if (mesh->is_degenerate(k))
            continue;
        const auto hit =
            ct::trace_one_bounce(ct::specular_triangle(*mesh, k), 0.3, 0.3, light, floor,
                                 ct::SpecularEvent::reflection, 1.5);
        if (hit)
            targets.emplace_back(k, hit->x2);
    }
    SolveOptions opt;
    opt.receiver_normal = Vec3(0, 1, 0);
    std::size_t paths = 0, exceeded = 0;
    for (const auto& [source, x2] : targets) {
        bool found = false;
        for (std::size_t k = 0; k < mesh->triangle_count(); ++k) {
            const auto tri = to_solver(ct::specular_triangle(*mesh, k));
            const auto r =
                solve_paths_with_stats(tri, light, x2, Event::reflection, 1.5, opt);
            paths += r.paths.size();
            exceeded += r.stats.work_exceeded ? 1 : 0;
            if (k == source)
                for (const SpecularPath& p : r.paths)
                    found = found || (std::fabs(p.u - 0.3) < 1e-7 && std::fabs(p.v - 0.3) < 1e-7);
        }
        EXPECT_TRUE(found) << "the traced path of triangle " << source << " at (0.3, 0.3) "
                           << "is not among its solutions";
    }
    EXPECT_GE(paths, targets.size());
    EXPECT_EQ(exceeded, 0u) << "solves that hit the work cap";
}

}  // namespace
}  // namespace caustics::solve

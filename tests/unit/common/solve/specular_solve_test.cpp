// SPDX-License-Identifier: Apache-2.0
// solve_paths against the forward oracle: round trips on curved triangles, the two
// preimages of a fold, and the irradiance of each path (dual numbers vs. differences).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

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

geometry::Receiver plane_at(double y) {
    return {Vec3(-20, y, -20), Vec3(40, 0, 0), Vec3(0, 0, 40)};
}

struct RoundTripCase {
    Event event;
    double light_y, receiver_y;
    std::uint64_t seed;
};

// Wavy-sheet triangles with randomly perturbed corner normals, a random (u, v), its
// forward-traced x2: the original (u, v) must be among the solutions, and every
// solution must trace to x2. The irradiance must match the oracle's differences.
void run_round_trip(const RoundTripCase& c) {
    const geometry::Mesh sheet = ct::wavy_sheet(6, 0.12, 1.0, Vec3(0.0), 1.0);
    std::mt19937_64 rng(c.seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    int checked = 0, irr_checked = 0, multi = 0;
    double worst_rel = 0.0;
    std::size_t isolated = 0, found_paths = 0, leaves = 0;
    for (int trial = 0; trial < 400; ++trial) {
        ct::SpecularTriangle t = ct::specular_triangle(
            sheet, static_cast<std::size_t>(uni(rng) * 0.999 *
                                            static_cast<double>(sheet.triangle_count())));
        for (Vec3& n : t.n)
            n = glm::normalize(n + 0.35 * Vec3(uni(rng) - 0.5, uni(rng) - 0.5,
                                               uni(rng) - 0.5));
        double u = uni(rng), v = uni(rng);
        if (u + v > 1.0) {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        ct::OracleSetup setup;
        setup.light = Vec3(4.0 * uni(rng) - 2.0, c.light_y, 4.0 * uni(rng) - 2.0);
        setup.receiver = plane_at(c.receiver_y);
        setup.event = c.event == Event::reflection ? ct::SpecularEvent::reflection
                                                   : ct::SpecularEvent::refraction;
        setup.ior = 1.5;
        const auto hit = ct::trace_one_bounce(t, u, v, setup);
        if (!hit)
            continue;
        SolveOptions opt;
        opt.receiver_normal = setup.receiver.normal();
        const SolveResult res =
            solve_paths_with_stats(to_solver(t), setup.light, hit->x2, c.event, 1.5, opt);
        ++checked;
        multi += res.paths.size() > 1 ? 1 : 0;
        leaves += res.stats.leaves;
        for (const SpecularPath& p : res.paths) {
            ++found_paths;
            isolated += p.isolated ? 1 : 0;
        }
        EXPECT_FALSE(res.stats.work_exceeded);
        const bool found = std::any_of(res.paths.begin(), res.paths.end(), [&](auto& p) {
            return std::fabs(p.u - u) <= 1e-7 && std::fabs(p.v - v) <= 1e-7;
        });
        EXPECT_TRUE(found) << "trial " << trial << " u " << u << " v " << v << " paths "
                           << res.paths.size();
        for (const SpecularPath& p : res.paths) {
            const auto back = ct::extend_one_bounce(t, p.u, p.v, setup);
            ASSERT_TRUE(back.has_value());
            EXPECT_TRUE(back->side_ok && back->tau > 0.0);
            EXPECT_LE(glm::length(back->x2 - hit->x2), 1e-9 * back->tau)
                << "trial " << trial;
            const auto fd = ct::irradiance_fd(t, p.u, p.v, setup);
            if (!fd.reliable || fd.discrepancy > 1e-3)
                continue;
            ++irr_checked;
            const double rel = std::fabs(p.irradiance - fd.value) / fd.value;
            worst_rel = std::max(worst_rel, rel);
            EXPECT_NEAR(p.irradiance, fd.value, 1e-5 * fd.value)
                << "trial " << trial;
        }
    }
    EXPECT_GT(checked, 150);
    EXPECT_GT(irr_checked, checked / 2);
    std::printf("round trip: %d solved, %d irradiance checks (worst rel %.2g), %d with "
                ">1 path; %zu / %zu paths Krawczyk-isolated, %zu unresolved leaves\n",
                checked, irr_checked, worst_rel, multi, isolated, found_paths, leaves);
}

TEST(SpecularSolve, RoundTripReflection) {
    run_round_trip({Event::reflection, 2.5, 1.5, 1});
}
TEST(SpecularSolve, RoundTripReflectionFarReceiver) {
    run_round_trip({Event::reflection, 1.2, 6.0, 2});
}
TEST(SpecularSolve, RoundTripRefractionEntering) {
    run_round_trip({Event::refraction, 2.5, -1.5, 3});
}
TEST(SpecularSolve, RoundTripRefractionExiting) {
    run_round_trip({Event::refraction, -2.5, 1.5, 4});
}

// folding_mirror: receiver points just inside the fold have two preimages on the
// triangle; the oracle's dense-seed Newton finds them, the solver must find both.
TEST(SpecularSolve, FoldingMirrorHasTwoSolutions) {
    const geometry::Mesh mesh = ct::folding_mirror(2.0);
    const ct::SpecularTriangle t = ct::specular_triangle(mesh, 0);
    ct::OracleSetup setup;
    setup.light = Vec3(0.0, 20.0, 0.0);
    setup.receiver = {Vec3(-0.5, 0.3, 1.5), Vec3(2, 0, 0), Vec3(0, 0, -3)};
    int pairs = 0;
    for (double x = -0.1; x <= 0.5 && pairs < 8; x += 0.01) {
        const Vec3 x2(x, 0.3, 0.0);
        const Vec2 target = setup.receiver.uv_of(x2);
        const ct::PathSum oracle = ct::sum_of_paths(t, setup, target);
        if (oracle.solutions.size() != 2)
            continue;
        ++pairs;
        SolveOptions opt;
        opt.receiver_normal = setup.receiver.normal();
        const auto paths =
            solve_paths(to_solver(t), setup.light, x2, Event::reflection, 1.0, opt);
        ASSERT_EQ(paths.size(), 2u) << "x " << x;
        for (const ct::PathSolution& s : oracle.solutions) {
            const bool found = std::any_of(paths.begin(), paths.end(), [&](auto& p) {
                return std::fabs(p.u - s.u) <= 1e-6 && std::fabs(p.v - s.v) <= 1e-6;
            });
            EXPECT_TRUE(found) << "x " << x << " oracle (" << s.u << ", " << s.v << ")";
            if (!s.irradiance.reliable)
                continue;
            for (const SpecularPath& p : paths) {
                if (std::fabs(p.u - s.u) <= 1e-6) {
                    EXPECT_NEAR(p.irradiance, s.irradiance.value,
                                1e-4 * s.irradiance.value + 2 * s.irradiance.error);
                }
            }
        }
    }
    EXPECT_GE(pairs, 2);
    std::printf("folding mirror: %d two-path receiver points matched\n", pairs);
}

// A tilted flat mirror: E = cos(theta_r) / R^2 with R = |x2 - L'|, L' the mirror
// image of the light (ALGORITHM-render §6.3), on a receiver with a tilted normal.
TEST(SpecularSolve, FlatMirrorMatchesMirrorImage) {
    const geometry::Mesh mesh = ct::square_mirror(Vec3(0.1, 0.0, -0.2), 1.0, 20.0);
    const Vec3 light(0.3, 2.0, 0.5);
    const Vec3 n_r = glm::normalize(Vec3(0.2, -1.0, 0.1));
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> uni(-1.5, 1.5);
    int found = 0;
    for (int trial = 0; trial < 60; ++trial) {
        const Vec3 x2(uni(rng), 2.5 + 0.3 * uni(rng), uni(rng));
        const ct::SpecularTriangle t0 = ct::specular_triangle(mesh, 0);
        const Vec3 n = glm::normalize(t0.n[0]);
        const Vec3 image = light - 2.0 * glm::dot(light - t0.p[0], n) * n;
        const double dist = glm::length(x2 - image);
        const double cos_r = std::fabs(glm::dot(n_r, x2 - image)) / dist;
        const double expected = cos_r / (dist * dist);
        SolveOptions opt;
        opt.receiver_normal = n_r;
        int count = 0;
        for (std::size_t k = 0; k < mesh.triangle_count(); ++k) {
            const auto paths = solve_paths(to_solver(ct::specular_triangle(mesh, k)),
                                           light, x2, Event::reflection, 1.0, opt);
            for (const SpecularPath& p : paths) {
                ++count;
                EXPECT_NEAR(p.irradiance, expected, 1e-10 * expected);
                EXPECT_NEAR(glm::length(p.x1 - light) + glm::length(x2 - p.x1), dist,
                            1e-10 * dist);
            }
        }
        EXPECT_LE(count, 1);
        found += count;
    }
    EXPECT_GT(found, 20);
}

}  // namespace
}  // namespace caustics::solve

// SPDX-License-Identifier: Apache-2.0
// solve_two_vertex_paths against forward-traced paths of the independent oracle
// (tests/support/two_vertex_oracle.h): random RR / RT / TR / TT configurations and photon
// pairs on the vendored meshes (slab.obj, ball80.obj) and on two facing mirrors. Every
// traced path must be found again, every returned path must trace to the target, and
// its irradiance must equal the oracle's finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <random>
#include <string>

#include <glm/geometric.hpp>

#include "common/scene/obj_loader.h"
#include "common/solve/two_vertex_solve.h"
#include "tests/support/procedural_meshes.h"
#include "tests/support/two_vertex_cases.h"

namespace caustics::solve {
namespace {

namespace ct = caustics::testing;

struct Tally {
    long targets = 0, missing = 0, paths = 0, bad_paths = 0, irr_checked = 0, work_exceeded = 0,
         boxes = 0;
    double worst_irr = 0.0;
};

// Solves the pair for the oracle path through (u1, v1) of `setup` and checks the result.
void check_target(const ct::TwoVertexSetup& setup, double u1, double v1, SolveMethod method,
                  Tally& t, const char* what) {
    const auto hit = ct::extend_two_vertex(setup, u1, v1);
    ASSERT_TRUE(hit && hit->admissible);
    const ChainVertex first = ct::to_solver(setup.first), second = ct::to_solver(setup.second);
    TwoVertexSolveOptions o;
    o.method = method;
    o.receiver_two_sided = setup.receiver_two_sided;
    const TwoVertexSolveResult r =
        solve_two_vertex_paths(first, second, setup.light, setup.receiver, hit->u3, hit->v3, o);
    ++t.targets;
    t.work_exceeded += r.stats.work_exceeded ? 1 : 0;
    t.boxes += static_cast<long>(r.stats.boxes);
    const bool found = std::any_of(r.paths.begin(), r.paths.end(), [&](const TwoVertexPath& p) {
        return std::max(std::fabs(p.u1 - u1), std::fabs(p.v1 - v1)) <= 1e-7;
    });
    if (!found) {
        ++t.missing;
        ADD_FAILURE() << what << ": traced path (" << u1 << ", " << v1 << ") not found ("
                      << r.paths.size() << " paths, " << r.stats.boxes << " boxes, "
                      << r.stats.leaves << " leaves)";
    }
    for (const TwoVertexPath& p : r.paths) {
        ++t.paths;
        const auto back = ct::extend_two_vertex(setup, p.u1, p.v1);
        const double len = back ? back->tau1 + back->tau2 : 0.0;
        const bool ok = back && back->sides_ok &&
                        glm::length(back->x3 - hit->x3) <= 1e-8 * len &&
                        std::isfinite(p.irradiance) && p.irradiance >= 0.0;
        if (!ok) {
            ++t.bad_paths;
            ADD_FAILURE() << what << ": returned path (" << p.u1 << ", " << p.v1
                          << ") does not trace to the target";
            continue;
        }
        const ct::IrradianceEstimate e = ct::two_vertex_irradiance_fd(setup, p.u1, p.v1);
        if (e.reliable) {
            ++t.irr_checked;
            const double err = std::fabs(p.irradiance - e.value);
            t.worst_irr = std::max(t.worst_irr, err / e.value);
            EXPECT_LE(err, 1e-4 * e.value + 2.0 * e.error) << what;
        }
    }
}

// 8 400 random configurations (4 chains x 3 ior x 700), fast method; with the rigorous
// and mesh tests below 10 850 traced paths in all.
TEST(TwoVertexSolve, RandomConfigurationsRecoverTracedPaths) {
    std::mt19937_64 rng(12021);
    Tally t;
    for (ct::TwoChain c :
         {ct::TwoChain::RR, ct::TwoChain::RT, ct::TwoChain::TR, ct::TwoChain::TT})
        for (double ior : {1.33, 1.5, 2.4})
            for (int k = 0; k < 700; ++k) {
                ct::TwoVertexSetup s;
                double u1 = 0, v1 = 0;
                while (!ct::random_two_vertex_setup(rng, c, ior, s, u1, v1)) {
                }
                check_target(s, u1, v1, SolveMethod::fast, t, ct::two_chain_name(c));
            }
    EXPECT_EQ(t.missing, 0);
    EXPECT_EQ(t.bad_paths, 0);
    // Independent random corner normals curve these triangles far more than mesh normals
    // do; a few solves near folds exceed max_boxes (reported; none missed a path here).
    EXPECT_LE(t.work_exceeded, t.targets / 100);
    EXPECT_GE(t.targets, 8400);
    EXPECT_GE(t.irr_checked, 8000);
    std::printf(
        "%ld targets, %ld missing, %ld paths, irradiance checked %ld (worst rel %.3g), "
        "work exceeded %ld, boxes per solve %.0f\n",
        t.targets, t.missing, t.paths, t.irr_checked, t.worst_irr, t.work_exceeded,
        static_cast<double>(t.boxes) / static_cast<double>(t.targets));
}

// The rigorous search alone on fewer configurations (the reference of the fast path).
TEST(TwoVertexSolve, RigorousSearchRecoversTracedPaths) {
    std::mt19937_64 rng(77);
    Tally t;
    for (ct::TwoChain c :
         {ct::TwoChain::RR, ct::TwoChain::RT, ct::TwoChain::TR, ct::TwoChain::TT})
        for (int k = 0; k < 150; ++k) {
            ct::TwoVertexSetup s;
            double u1 = 0, v1 = 0;
            while (!ct::random_two_vertex_setup(rng, c, k % 2 ? 1.5 : 2.4, s, u1, v1)) {
            }
            check_target(s, u1, v1, SolveMethod::rigorous, t, ct::two_chain_name(c));
        }
    EXPECT_EQ(t.missing, 0);
    EXPECT_EQ(t.bad_paths, 0);
    EXPECT_LE(t.work_exceeded, t.targets / 100);
    EXPECT_GE(t.targets, 600);
}

// Ray-triangle hit (Moller-Trumbore); t > 0 or nullopt.
std::optional<double> ray_hit(const Vec3& o, const Vec3& d, const ct::SpecularTriangle& tri) {
    const Vec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
    const Vec3 pv = glm::cross(d, e2);
    const double det = glm::dot(e1, pv);
    if (std::fabs(det) < 1e-14)
        return std::nullopt;
    const Vec3 tv = o - tri.p[0];
    const double u = glm::dot(tv, pv) / det;
    const Vec3 qv = glm::cross(tv, e1);
    const double v = glm::dot(d, qv) / det;
    const double t = glm::dot(e2, qv) / det;
    if (u < 0.0 || v < 0.0 || u + v > 1.0 || !(t > 1e-9))
        return std::nullopt;
    return t;
}

struct MeshScene {
    const char* name;
    geometry::Mesh first, second;  // the objects allowed at vertex 1 and vertex 2
    bool same_object;
    ct::SpecularEvent e1, e2;
    double ior;
    Vec3 light;
    geometry::Receiver receiver;
};

// Photons: a random point of a random first-object triangle, its scattered ray, the
// nearest second-object triangle along it (never the same triangle), then the oracle's
// two-vertex trace; admissible paths that land on the receiver are solved for.
void run_mesh_scene(const MeshScene& m, int wanted, std::uint64_t seed, Tally& t) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    int got = 0;
    for (long draws = 0; got < wanted; ++draws) {
        ASSERT_LT(draws, 400L * wanted) << m.name << ": too few traced paths";
        const auto i = static_cast<std::size_t>(uni(rng) * 0.999999 *
                                                static_cast<double>(m.first.triangle_count()));
        if (m.first.degenerate[i])
            continue;
        double u = uni(rng), v = uni(rng);
        if (u + v > 1.0) {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        ct::OracleSetup one;
        one.light = m.light;
        one.receiver = m.receiver;
        one.event = m.e1;
        one.ior = m.ior;
        const ct::SpecularTriangle t1 = ct::specular_triangle(m.first, i);
        const auto h1 = ct::extend_one_bounce(t1, u, v, one);
        if (!h1)
            continue;
        std::optional<std::size_t> best;
        double best_t = 0.0;
        for (std::size_t j = 0; j < m.second.triangle_count(); ++j) {
            if ((m.same_object && j == i) || m.second.degenerate[j])
                continue;
            const auto th = ray_hit(h1->x1, h1->outgoing, ct::specular_triangle(m.second, j));
            if (th && (!best || *th < best_t)) {
                best = j;
                best_t = *th;
            }
        }
        if (!best)
            continue;
        ct::TwoVertexSetup s;
        s.light = m.light;
        s.receiver = m.receiver;
        s.first = {t1, m.e1, m.ior};
        s.second = {ct::specular_triangle(m.second, *best), m.e2, m.ior};
        const auto hit = ct::extend_two_vertex(s, u, v);
        if (!hit || !hit->admissible || !hit->on_receiver)
            continue;
        ++got;
        check_target(s, u, v, SolveMethod::fast, t, m.name);
    }
}

geometry::Mesh load(const char* name) {
    auto mesh = scene::load_obj(std::filesystem::path(CAUSTICS_TEST_MESHES) / name);
    EXPECT_TRUE(mesh.has_value()) << name;
    return mesh ? *mesh : geometry::Mesh{};
}

// TT through the vendored slab (vertical wavy sheet, x, y in [-1, 1] x [0, 2]) and ball80
// (unit sphere), RR between two facing wavy mirrors, TR / RT between a glass ball and a
// mirror: 1 850 photon paths in all.
TEST(TwoVertexSolve, MeshPhotonPathsAreFound) {
    const geometry::Mesh slab = load("slab.obj");
    const geometry::Mesh ball = load("ball80.obj");
    ASSERT_GT(slab.triangle_count(), 0u);
    ASSERT_GT(ball.triangle_count(), 0u);
    const geometry::Mesh lower = ct::wavy_sheet(4, 0.15, 1.0, Vec3(0.0), 1.0);
    geometry::Mesh upper = ct::wavy_sheet(4, 0.15, 1.0, Vec3(1.2, 2.0, 0.0), 1.0);
    ct::flip_normals(upper);     // facing down, towards the lower mirror
    ct::reverse_winding(upper);  // and its face normal with them
    const geometry::Mesh floor_mirror = ct::square_mirror(Vec3(0.0, -1.5, 0.0), 2.0);
    const geometry::Receiver behind_slab{Vec3(-3, -2, 2.5), Vec3(0, 6, 0), Vec3(6, 0, 0)};
    const geometry::Receiver below{Vec3(-4, -3, -4), Vec3(0, 0, 8), Vec3(8, 0, 0)};
    const geometry::Receiver above{Vec3(-4, 4, -4), Vec3(8, 0, 0), Vec3(0, 0, 8)};
    const geometry::Receiver right{Vec3(2, -1, -4), Vec3(0, 0, 8), Vec3(8, 0, 0)};
    const ct::SpecularEvent R = ct::SpecularEvent::reflection;
    const ct::SpecularEvent T = ct::SpecularEvent::refraction;
    const MeshScene scenes[] = {
        {"slab TT", slab, slab, true, T, T, 1.5, Vec3(0.4, 1.4, -3.0), behind_slab},
        {"slab TT ior 2.4", slab, slab, true, T, T, 2.4, Vec3(-0.3, 1.0, -2.5), behind_slab},
        {"ball80 TT", ball, ball, true, T, T, 1.5, Vec3(0.3, 3.0, 0.2), below},
        {"mirrors RR", lower, upper, false, R, R, 1.5, Vec3(-2.0, 3.0, 0.1), right},
        {"ball TR", ball, floor_mirror, false, T, R, 1.33, Vec3(0.2, 4.0, 0.1), above},
        {"ball RT", floor_mirror, ball, false, R, T, 1.5, Vec3(2.5, 2.5, 0.3), above},
    };
    Tally t;
    std::uint64_t seed = 100;
    for (const MeshScene& m : scenes) {
        Tally one;
        const bool ball_tt = std::string(m.name) == "ball80 TT";
        run_mesh_scene(m, ball_tt ? 150 : (m.e1 == m.e2 && m.e1 == T ? 400 : 300), seed++, one);
        std::printf(
            "%s: %ld targets, %ld missing, %ld paths, irradiance checked %ld, work "
            "exceeded %ld, boxes per solve %.0f\n",
            m.name, one.targets, one.missing, one.paths, one.irr_checked, one.work_exceeded,
            static_cast<double>(one.boxes) / static_cast<double>(one.targets));
        // The coarse ball's grazing exits (near-critical angles over large parts of T1)
        // need more than max_boxes in some solves; elsewhere the cap is never reached.
        if (std::string(m.name).find("ball80") == std::string::npos) {
            EXPECT_EQ(one.work_exceeded, 0) << m.name;
        }
        t.targets += one.targets;
        t.missing += one.missing;
        t.bad_paths += one.bad_paths;
        t.work_exceeded += one.work_exceeded;
        t.irr_checked += one.irr_checked;
    }
    EXPECT_EQ(t.missing, 0);
    EXPECT_EQ(t.bad_paths, 0);
    EXPECT_GE(t.targets, 1850);
    EXPECT_GE(t.irr_checked, 1500);
}

}  // namespace
}  // namespace caustics::solve

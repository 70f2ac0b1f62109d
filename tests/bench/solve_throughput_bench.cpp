// SPDX-License-Identifier: Apache-2.0
// caustics-solve-throughput: throughput of the exact specular path solver (solve_paths) on the
// Plane scene (light (3, 1, 4), floor y = 0, reflection): every triangle of a mesh
// against receiver points that do receive caustic light (traced forward from random
// triangles at (u, v) = (0.3, 0.3)), then the triangles that hold a path, repeated.
// A measurement, never a test: the correctness of the same loop is the unit test
// SpecularSolveCases.Plane1kTracedTargetsAreFound.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "common/scene/obj_loader.h"
#include "common/solve/specular_solve.h"
#include "tests/support/forward_oracle.h"

namespace {

using namespace caustics;
namespace ct = caustics::testing;

constexpr const char* k_usage = R"(usage: caustics-solve-throughput MESH.obj [options]

Solves every triangle of MESH.obj (the Plane scene: light (3, 1, 4), floor y = 0,
reflection) against receiver points traced forward from the mesh, and reports solves per
second over all triangles and over the triangles that hold a path.

  --targets N   receiver points (default 20)
  --reps N      repetitions of the triangles holding a path (default 10)
  --seed N      seed of the target draws (default 24)

Exit status 0; 1 when the mesh does not load; 3 when a traced path is not found again
(the solver is wrong, the timings mean nothing).
)";

bounds::SpecularTriangle to_solver(const ct::SpecularTriangle& t) {
    return {t.p[0], t.p[1] - t.p[0], t.p[2] - t.p[0], t.n[0], t.n[1] - t.n[0],
            t.n[2] - t.n[0]};
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
    std::string mesh_path;
    std::size_t target_count = 20;
    int reps = 10;
    std::uint64_t seed = 24;
    for (int k = 1; k < argc; ++k) {
        const std::string arg = argv[k];
        auto next = [&]() -> std::string {
            if (k + 1 >= argc) {
                std::fprintf(stderr, "caustics-solve-throughput: %s needs a value\n",
                             arg.c_str());
                std::exit(2);
            }
            return argv[++k];
        };
        if (arg == "-h" || arg == "--help") {
            std::fputs(k_usage, stdout);
            return 0;
        } else if (arg == "--targets") {
            target_count = static_cast<std::size_t>(std::atol(next().c_str()));
        } else if (arg == "--reps") {
            reps = std::atoi(next().c_str());
        } else if (arg == "--seed") {
            seed = static_cast<std::uint64_t>(std::atoll(next().c_str()));
        } else if (mesh_path.empty() && arg[0] != '-') {
            mesh_path = arg;
        } else {
            std::fprintf(stderr, "caustics-solve-throughput: unknown argument '%s'\n%s",
                         arg.c_str(), k_usage);
            return 2;
        }
    }
    if (mesh_path.empty() || target_count == 0 || reps < 1) {
        std::fputs(k_usage, stderr);
        return 2;
    }
    auto mesh = scene::load_obj(mesh_path);
    if (!mesh) {
        std::fprintf(stderr, "caustics-solve-throughput: error: %s\n",
                     mesh.error().message.c_str());
        return 1;
    }
    const Vec3 light(3.0, 1.0, 4.0);
    const geometry::Receiver floor{Vec3(-3, 0, 3), Vec3(6, 0, 0), Vec3(0, 0, -6)};
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<std::pair<std::size_t, Vec3>> targets;  // source triangle, x2
    for (std::size_t draws = 0; targets.size() < target_count; ++draws) {
        if (draws > 100 * target_count + 1000) {
            std::fprintf(stderr,
                         "caustics-solve-throughput: too few traced paths reach the floor "
                         "(%zu of %zu)\n",
                         targets.size(), target_count);
            return 1;
        }
        const auto k = static_cast<std::size_t>(
            uni(rng) * 0.999 * static_cast<double>(mesh->triangle_count()));
        if (mesh->is_degenerate(k))
            continue;
        const auto hit = ct::trace_one_bounce(ct::specular_triangle(*mesh, k), 0.3, 0.3, light,
                                              floor, ct::SpecularEvent::reflection, 1.5);
        if (hit)
            targets.emplace_back(k, hit->x2);
    }
    solve::SolveOptions opt;
    opt.receiver_normal = Vec3(0, 1, 0);
    std::size_t solves = 0, paths = 0, boxes = 0, exceeded = 0, lost = 0;
    std::vector<std::pair<std::size_t, Vec3>> with_paths;
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& [source, x2] : targets) {
        bool found = false;
        for (std::size_t k = 0; k < mesh->triangle_count(); ++k) {
            const auto r = solve::solve_paths_with_stats(
                to_solver(ct::specular_triangle(*mesh, k)), light, x2,
                solve::Event::reflection, 1.5, opt);
            ++solves;
            paths += r.paths.size();
            boxes += r.stats.boxes;
            exceeded += r.stats.work_exceeded ? 1 : 0;
            if (!r.paths.empty())
                with_paths.emplace_back(k, x2);
            if (k == source)
                for (const solve::SpecularPath& p : r.paths)
                    found = found ||
                            (std::fabs(p.u - 0.3) < 1e-7 && std::fabs(p.v - 0.3) < 1e-7);
        }
        lost += found ? 0 : 1;
    }
    const double s_all = seconds_since(t0);
    // The triangles that do hold a path (Krawczyk + Newton run), `reps` times each.
    std::size_t empty = 0;
    const auto t1 = std::chrono::steady_clock::now();
    for (int rep = 0; rep < reps; ++rep)
        for (const auto& [k, x2] : with_paths)
            empty += solve::solve_paths(to_solver(ct::specular_triangle(*mesh, k)), light, x2,
                                        solve::Event::reflection, 1.5, opt)
                         .empty();
    const double s_hold = seconds_since(t1);
    std::printf("mesh %s: %zu triangles, %zu targets\n", mesh_path.c_str(),
                mesh->triangle_count(), targets.size());
    std::printf("all triangles: %zu solves in %.3f s = %.0f solves/s, %zu paths, %.2f "
                "boxes/solve, %zu over the work cap\n",
                solves, s_all, static_cast<double>(solves) / s_all, paths,
                static_cast<double>(boxes) / static_cast<double>(solves), exceeded);
    std::printf("triangles holding a path: %.0f solves/s (%zu pairs x %d)\n",
                static_cast<double>(reps) * static_cast<double>(with_paths.size()) / s_hold,
                with_paths.size(), reps);
    if (lost > 0 || empty > 0) {
        std::fprintf(stderr, "caustics-solve-throughput: %zu traced paths not found again, %zu "
                             "repeated solves empty\n", lost, empty);
        return 3;
    }
    return 0;
}

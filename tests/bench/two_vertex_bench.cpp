// SPDX-License-Identifier: Apache-2.0
// caustics-two-vertex-bench: time per solve_two_vertex_paths call for TT pairs of a glass
// mesh (default tests/data/meshes/slab.obj). Photon pairs: a random point of a random
// triangle, its refracted ray, the nearest other triangle along it, the receiver point
// the oracle traces (tests/support/two_vertex_oracle.h): solves that find a path.
// Random pairs: the same targets with a random second triangle: solves that mostly find
// none. A measurement, never a test: the smoke test only checks that it runs and that
// every photon path is found again (exit 1 otherwise).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "common/scene/obj_loader.h"
#include "common/solve/two_vertex_solve.h"
#include "tests/support/two_vertex_cases.h"

namespace {

using namespace caustics;
namespace ct = caustics::testing;

constexpr const char* k_usage =
    R"(usage: caustics-two-vertex-bench MESH.obj [--targets N] [--reps R]
                                  [--ior X]

Times solve_two_vertex_paths (TT, one thread) on pairs of MESH's triangles: photon
pairs (a traced path exists) and random pairs (mostly none), fast and rigorous
methods; prints median and p90 microseconds per solve and boxes per solve.
Light (0.4, 1.4, -3), receiver z = 2.5 facing -z (the slab.obj setup of the tests).

  --targets N  photon targets (default 200)
  --reps R     time each solve R times, keep the fastest (default 3)
  --ior X      index of refraction (default 1.5)
  -h, --help   show this help
)";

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

struct Job {
    ct::TwoVertexSetup setup;
    double u1 = 0, v1 = 0, u3 = 0, v3 = 0;
};

struct Timing {
    std::vector<double> us;
    double boxes = 0, leaves = 0, isolated = 0, searched = 0;
    std::size_t paths = 0;
};

double quantile(std::vector<double> v, double q) {
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

Timing run(const std::vector<Job>& jobs, solve::SolveMethod method, int reps, bool check,
           bool& all_found) {
    Timing t;
    solve::TwoVertexSolveOptions o;
    o.method = method;
    for (const Job& j : jobs) {
        const solve::ChainVertex f = ct::to_solver(j.setup.first);
        const solve::ChainVertex g = ct::to_solver(j.setup.second);
        double best = 1e300;
        solve::TwoVertexSolveResult r;
        for (int k = 0; k < reps; ++k) {
            const auto t0 = std::chrono::steady_clock::now();
            r = solve::solve_two_vertex_paths(f, g, j.setup.light, j.setup.receiver, j.u3, j.v3,
                                              o);
            const auto t1 = std::chrono::steady_clock::now();
            best = std::min(best, std::chrono::duration<double, std::micro>(t1 - t0).count());
        }
        t.us.push_back(best);
        t.boxes += static_cast<double>(r.stats.boxes);
        t.leaves += static_cast<double>(r.stats.leaves);
        t.isolated += static_cast<double>(r.stats.isolated);
        t.searched += static_cast<double>(r.stats.searched);
        t.paths += r.paths.size();
        if (check && std::none_of(r.paths.begin(), r.paths.end(), [&](const auto& p) {
                return std::max(std::fabs(p.u1 - j.u1), std::fabs(p.v1 - j.v1)) <= 1e-7;
            }))
            all_found = false;
    }
    return t;
}

void print(const char* what, const char* method, const Timing& t) {
    const double n = t.us.empty() ? 1.0 : static_cast<double>(t.us.size());
    std::printf(
        "TT %-13s %-9s solves %5zu  paths %5zu  median %9.1f us  p90 %9.1f us  "
        "per solve: boxes %7.1f  leaves %6.1f  isolated %4.2f  branches searched "
        "%4.2f\n",
        what, method, t.us.size(), t.paths, quantile(t.us, 0.5), quantile(t.us, 0.9),
        t.boxes / n, t.leaves / n, t.isolated / n, t.searched / n);
}

}  // namespace

int main(int argc, char** argv) {
    std::string mesh_path;
    int targets = 200, reps = 3;
    double ior = 1.5;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            std::fputs(k_usage, stdout);
            return 0;
        }
        if ((a == "--targets" || a == "--reps" || a == "--ior") && i + 1 < argc) {
            const double x = std::atof(argv[++i]);
            if (a == "--targets")
                targets = static_cast<int>(x);
            else if (a == "--reps")
                reps = static_cast<int>(x);
            else
                ior = x;
        } else if (!a.empty() && a[0] != '-' && mesh_path.empty()) {
            mesh_path = a;
        } else {
            std::fprintf(stderr, "caustics-two-vertex-bench: bad argument '%s'\n%s", a.c_str(),
                         k_usage);
            return 2;
        }
    }
    if (mesh_path.empty() || targets < 1 || reps < 1 || !(ior > 0.0)) {
        std::fputs(k_usage, stderr);
        return 2;
    }
    auto mesh = scene::load_obj(mesh_path);
    if (!mesh) {
        std::fprintf(stderr, "caustics-two-vertex-bench: cannot load %s: %s\n",
                     mesh_path.c_str(), mesh.error().message.c_str());
        return 1;
    }
    const std::size_t n = mesh->triangle_count();
    const Vec3 light(0.4, 1.4, -3.0);
    const geometry::Receiver receiver{Vec3(-3, -2, 2.5), Vec3(0, 6, 0), Vec3(6, 0, 0)};
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<Job> photon, random_pairs;
    for (long draws = 0; static_cast<int>(photon.size()) < targets; ++draws) {
        if (draws > 1000L * targets) {
            std::fprintf(stderr, "caustics-two-vertex-bench: too few traced paths\n");
            return 1;
        }
        const auto i = static_cast<std::size_t>(uni(rng) * 0.999999 * static_cast<double>(n));
        if (mesh->is_degenerate(i))
            continue;
        double u = uni(rng), v = uni(rng);
        if (u + v > 1.0) {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        ct::OracleSetup one;
        one.light = light;
        one.receiver = receiver;
        one.event = ct::SpecularEvent::refraction;
        one.ior = ior;
        const ct::SpecularTriangle t1 = ct::specular_triangle(*mesh, i);
        const auto h1 = ct::extend_one_bounce(t1, u, v, one);
        if (!h1)
            continue;
        std::optional<std::size_t> best;
        double best_t = 0.0;
        for (std::size_t j = 0; j < n; ++j) {
            if (j == i || mesh->is_degenerate(j))
                continue;
            const auto th = ray_hit(h1->x1, h1->outgoing, ct::specular_triangle(*mesh, j));
            if (th && (!best || *th < best_t)) {
                best = j;
                best_t = *th;
            }
        }
        if (!best)
            continue;
        Job job;
        job.setup.light = light;
        job.setup.receiver = receiver;
        job.setup.first = {t1, ct::SpecularEvent::refraction, ior};
        job.setup.second = {ct::specular_triangle(*mesh, *best), ct::SpecularEvent::refraction,
                            ior};
        const auto hit = ct::extend_two_vertex(job.setup, u, v);
        if (!hit || !hit->admissible || !hit->on_receiver)
            continue;
        job.u1 = u;
        job.v1 = v;
        job.u3 = hit->u3;
        job.v3 = hit->v3;
        photon.push_back(job);
        Job other = job;
        std::size_t k = i;
        while (k == i || mesh->is_degenerate(k))
            k = static_cast<std::size_t>(uni(rng) * 0.999999 * static_cast<double>(n));
        other.setup.second.tri = ct::specular_triangle(*mesh, k);
        random_pairs.push_back(other);
    }
    std::printf("caustics-two-vertex-bench: %s, %zu triangles, ior %.3g, %d reps\n",
                mesh_path.c_str(), n, ior, reps);
    bool all_found = true, ignored = true;
    print("photon pairs", "fast", run(photon, solve::SolveMethod::fast, reps, true, all_found));
    print("photon pairs", "rigorous",
          run(photon, solve::SolveMethod::rigorous, reps, true, all_found));
    print("random pairs", "fast",
          run(random_pairs, solve::SolveMethod::fast, reps, false, ignored));
    print("random pairs", "rigorous",
          run(random_pairs, solve::SolveMethod::rigorous, reps, false, ignored));
    if (!all_found) {
        std::fprintf(stderr, "caustics-two-vertex-bench: a photon path was not found again\n");
        return 1;
    }
    return 0;
}

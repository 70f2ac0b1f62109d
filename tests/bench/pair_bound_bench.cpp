// SPDX-License-Identifier: Apache-2.0
// Times bound_pair (two-bounce conservative bounds) on the candidate pairs of a glass mesh
// in the Slab set-up of ALGORITHM-two-bounce §9.2 (light (1, 2, -2), receiver the floor
// y = 0, x, z in [-3, 3], facing up): candidate_pairs first, then a seeded sample of the
// candidates bounded on one thread; prints CPU ms per pair (thread CPU time), nodes,
// entries and the share of unbounded entries, with the load average. A measurement,
// never a timed test.
//   caustics-pair-bound-bench MESH.obj [--chain TT|RR|RT|TR] [--ior X] [--pairs N]
//                             [--res R] [--min-box X] [--alpha X] [--sigma X] [--verbose]
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "common/bounds/pair_bounder.h"
#include "common/bounds/pair_candidates.h"
#include "common/scene/obj_loader.h"

namespace {

using namespace caustics;

double thread_cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string load_average() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a + " " + b + " " + c;
}

int usage() {
    std::fprintf(stderr,
                 "usage: caustics-pair-bound-bench MESH.obj [--chain TT|RR|RT|TR] [--ior X] "
                 "[--pairs N] [--res R] [--min-box X] [--alpha X] [--sigma X] [--verbose]\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2)
        return usage();
    std::string path, chain_name = "TT";
    double ior = 1.5;
    std::size_t sample = 2000;
    int res = 512;
    bounds::BoundParams params;
    bool verbose = false;
    for (int k = 1; k < argc; ++k) {
        const std::string arg = argv[k];
        if (arg == "--verbose") {
            verbose = true;
            continue;
        }
        if (arg.rfind("--", 0) != 0) {
            path = arg;
            continue;
        }
        if (k + 1 >= argc) {
            std::fprintf(stderr, "caustics-pair-bound-bench: %s needs a value\n", arg.c_str());
            return 2;
        }
        const std::string v = argv[++k];
        if (arg == "--chain")
            chain_name = v;
        else if (arg == "--ior")
            ior = std::stod(v);
        else if (arg == "--pairs")
            sample = std::stoul(v);
        else if (arg == "--res")
            res = std::stoi(v);
        else if (arg == "--min-box")
            params.min_box = std::stod(v);
        else if (arg == "--alpha")
            params.alpha = std::stod(v);
        else if (arg == "--sigma")
            params.sigma = std::stod(v);
        else
            return usage();
    }
    const auto chain = scene::parse_chain(chain_name);
    if (path.empty() || !chain)
        return usage();
    if (const auto problem = bounds::check_bound_params(params)) {
        std::fprintf(stderr, "caustics-pair-bound-bench: %s %s\n", problem->field.c_str(),
                     problem->rule.c_str());
        return 2;
    }
    auto mesh = scene::load_obj(path);
    if (!mesh) {
        std::fprintf(stderr, "caustics-pair-bound-bench: %s\n", mesh.error().message.c_str());
        return 1;
    }
    std::vector<bounds::SpecularTriangle> tris;
    for (std::size_t t = 0; t < mesh->triangle_count(); ++t)
        tris.push_back(bounds::specular_triangle_of(*mesh, t));
    const std::vector<double> iors(tris.size(), ior);
    const Vec3 light(1.0, 2.0, -2.0);
    const geometry::Receiver floor{Vec3(-3.0, 0.0, -3.0), Vec3(0.0, 0.0, 6.0),
                                   Vec3(6.0, 0.0, 0.0)};
    bounds::PairStageCounts counts;
    std::vector<bounds::TrianglePair> pairs =
        bounds::candidate_pairs(*chain, tris, iors, tris, iors, light, floor, &counts);
    std::mt19937_64 rng(7);
    std::shuffle(pairs.begin(), pairs.end(), rng);
    if (pairs.size() > sample)
        pairs.resize(sample);
    std::vector<double> ms;
    bounds::PairStats stats;
    std::size_t entries = 0, unbounded = 0, with_cells = 0;
    const double t0 = thread_cpu_seconds();
    for (const auto& p : pairs) {
        bounds::PairJob job;
        job.first = tris[p.first];
        job.second = tris[p.second];
        job.chain = *chain;
        job.ior1 = job.ior2 = ior;
        const double a = thread_cpu_seconds();
        const auto cells = bounds::bound_pair(job, light, floor, res, params, &stats);
        ms.push_back(1e3 * (thread_cpu_seconds() - a));
        if (verbose)
            std::printf("pair (%u, %u): %.3f ms, %zu cells\n", p.first, p.second, ms.back(),
                        cells.size());
        entries += cells.size();
        with_cells += !cells.empty();
        for (const auto& c : cells)
            unbounded += c.bound >= bounds::k_unbounded;
    }
    const double total = thread_cpu_seconds() - t0;
    std::sort(ms.begin(), ms.end());
    auto q = [&](double f) {
        return ms.empty()
                   ? 0.0
                   : ms[static_cast<std::size_t>(f * static_cast<double>(ms.size() - 1))];
    };
    const double n = std::max<double>(1.0, static_cast<double>(pairs.size()));
    std::printf(
        "mesh %s chain %s: %zu triangles, %llu candidate pairs, %zu bounded (seeded "
        "sample), res %d, min_box %g, alpha %g, sigma %g\n",
        path.c_str(), chain_name.c_str(), tris.size(),
        static_cast<unsigned long long>(counts.domain), pairs.size(), res, params.min_box,
        params.alpha, params.sigma);
    std::printf(
        "CPU per pair: mean %.3f ms, median %.3f ms, p90 %.3f ms, p99 %.3f ms, max "
        "%.3f ms (total %.2f s)\n",
        1e3 * total / n, q(0.5), q(0.9), q(0.99), q(1.0), total);
    std::printf(
        "nodes/pair %.1f, leaves/pair %.1f, pairs with entries %zu (%ld saturated: "
        "one unbounded leaf covers the whole grid), entries %zu (%.1f %% unbounded), "
        "max depth %d\n",
        static_cast<double>(stats.nodes) / n, static_cast<double>(stats.leaves) / n, with_cells,
        stats.saturated, entries,
        entries ? 100.0 * static_cast<double>(unbounded) / static_cast<double>(entries) : 0.0,
        stats.max_depth);
    std::printf("load average %s\n", load_average().c_str());
    return 0;
}

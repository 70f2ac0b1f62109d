// SPDX-License-Identifier: Apache-2.0
// caustics-bounds-bench: precompute cost and bound tightness of one scene's first
// one-bounce table: time per triangle and per node, entries, and bound / true irradiance
// over forward-traced paths, for the sum-over-sub-domains splat and the reference's
// max-only splat.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/bounds/table_compute.h"
#include "common/util/parallel.h"
#include "common/scene/scene.h"
#include "tests/support/path_sampler.h"

namespace {

using namespace caustics;

constexpr const char* k_usage = R"(usage: caustics-bounds-bench SCENE.json [options]

Computes the scene's first one-bounce table (chain R or T, light 0, receiver 0) and
reports precompute cost and bound tightness against forward-traced paths.

  --threads N     worker threads (default: all cores); repeatable: --threads 1,2
  --samples N     forward-traced paths for bound/true (default 100000)
  --modes LIST    sum, max or sum,max (default sum,max)
  --csv FILE      append one CSV row per run (no header): scene,mode,threads,
                  seconds,ms_per_triangle,nodes_per_triangle,us_per_node,entries,
                  median,p99,samples,unbounded,missing,triangles
)";

struct Run {
    std::string mode;
    int threads = 1;
    bounds::TableReport report;
    std::size_t entries = 0;
    double median = 0, p99 = 0;
    std::size_t samples = 0, unreliable = 0, unbounded = 0, violations = 0;
};

double percentile(std::vector<double> v, double q) {
    if (v.empty())
        return 0.0;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
    return v[k];
}

std::vector<int> parse_list(const std::string& text) {
    std::vector<int> out;
    for (std::size_t p = 0; p < text.size();) {
        const std::size_t q = std::min(text.find(',', p), text.size());
        out.push_back(std::atoi(text.substr(p, q - p).c_str()));
        p = q + 1;
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    std::string scene_path, csv_path;
    std::vector<int> threads_list = {default_thread_count()};
    std::vector<std::string> modes = {"sum", "max"};
    std::size_t samples = 100000;
    for (int k = 1; k < argc; ++k) {
        const std::string arg = argv[k];
        auto next = [&]() -> std::string {
            if (k + 1 >= argc) {
                std::fprintf(stderr, "caustics-bounds-bench: %s needs a value\n", arg.c_str());
                std::exit(2);
            }
            return argv[++k];
        };
        if (arg == "-h" || arg == "--help") {
            std::fputs(k_usage, stdout);
            return 0;
        } else if (arg == "--threads") {
            threads_list = parse_list(next());
        } else if (arg == "--samples") {
            samples = static_cast<std::size_t>(std::atol(next().c_str()));
        } else if (arg == "--modes") {
            const std::string m = next();
            modes.clear();
            if (m.find("sum") != std::string::npos) modes.push_back("sum");
            if (m.find("max") != std::string::npos) modes.push_back("max");
        } else if (arg == "--csv") {
            csv_path = next();
        } else if (scene_path.empty() && arg[0] != '-') {
            scene_path = arg;
        } else {
            std::fprintf(stderr, "caustics-bounds-bench: unknown argument '%s'\n%s",
                         arg.c_str(), k_usage);
            return 2;
        }
    }
    if (scene_path.empty()) {
        std::fputs(k_usage, stderr);
        return 2;
    }
    auto scene = scene::load_scene(scene_path);
    if (!scene) {
        std::fprintf(stderr, "caustics-bounds-bench: error: %s\n", scene.error().message.c_str());
        return 1;
    }
    scene::Chain chain = scene::Chain::R;
    bool found = false;
    for (scene::Chain c : scene->effects.chains)
        if (!found && (c == scene::Chain::R || c == scene::Chain::T)) {
            chain = c;
            found = true;
        }
    if (!found || scene->receivers.empty()) {
        std::fprintf(stderr, "caustics-bounds-bench: the scene calls for no R or T table\n");
        return 1;
    }
    const bounds::TableSpec spec{chain, 0, 0};
    const bounds::BoundParams params = bounds::bound_params_of(*scene);
    // Forward-traced paths (independent oracle) over all specular triangles.
    std::vector<testing::TriangleRef> refs;
    double ior = 1.5;
    for (int o : bounds::specular_objects_for(*scene, chain)) {
        auto more = testing::triangle_refs(scene->mesh_of(static_cast<std::size_t>(o)), o);
        refs.insert(refs.end(), more.begin(), more.end());
        ior = scene->material_of(static_cast<std::size_t>(o)).ior;
    }
    testing::OracleSetup setup;
    setup.light = scene->lights[0].position;
    setup.receiver = scene->receivers[0].quad;
    setup.res = scene->caustics.grid_resolution;
    setup.event = chain == scene::Chain::R ? testing::SpecularEvent::reflection
                                           : testing::SpecularEvent::refraction;
    setup.ior = ior;
    testing::SampleStats sample_stats;
    const auto paths = testing::sample_paths(refs, setup, samples, 1, {}, &sample_stats);

    std::vector<Run> runs;
    // Per path, the bound of the first run of each mode (NaN where not counted), for the
    // tail report: how much of a high bound / true comes from the sum over sub-domains.
    std::vector<double> sum_bounds, max_bounds;
    for (const std::string& mode : modes)
        for (int threads : threads_list) {
            Run run;
            run.mode = mode;
            run.threads = threads;
            bounds::ComputeOptions options;
            options.threads = threads;
            options.progress = false;
            options.max_only = mode == "max";
            const table::Table t = bounds::compute_table(*scene, spec, params, options,
                                                         &run.report);
            run.entries = t.entry_count();
            std::vector<double> ratios;
            std::vector<double>& path_bounds = mode == "max" ? max_bounds : sum_bounds;
            const bool keep = path_bounds.empty();
            if (keep)
                path_bounds.assign(paths.size(), std::nan(""));
            for (std::size_t k = 0; k < paths.size(); ++k) {
                const auto& p = paths[k];
                if (!p.irradiance.reliable) {
                    ++run.unreliable;
                    continue;
                }
                ++run.samples;
                const auto tuple = t.header().tuples.encode(static_cast<std::uint32_t>(p.object),
                                                            static_cast<std::uint32_t>(p.triangle));
                const auto e = t.find(static_cast<std::uint32_t>(p.cell.i),
                                      static_cast<std::uint32_t>(p.cell.j), tuple);
                const double truth = p.irradiance.value - p.irradiance.error;
                if (!e || e->bound < truth) {
                    ++run.violations;
                    continue;
                }
                if (e->bound >= bounds::k_unbounded) {
                    ++run.unbounded;
                    continue;
                }
                if (p.irradiance.value > 0.0) {
                    ratios.push_back(e->bound / p.irradiance.value);
                    if (keep)
                        path_bounds[k] = e->bound;
                }
            }
            run.median = percentile(ratios, 0.5);
            run.p99 = percentile(ratios, 0.99);
            runs.push_back(run);
        }
    std::printf("scene %s, chain %s, %zu triangles, res %d, %zu paths traced (%zu admissible)\n",
                scene_path.c_str(), std::string(scene::chain_name(chain)).c_str(), refs.size(),
                scene->caustics.grid_resolution, sample_stats.drawn, sample_stats.admissible);
    std::printf("%-4s %7s %9s %10s %10s %11s %9s %10s %9s %9s %9s %9s\n", "mode",
                "threads", "wall_s", "ms/tri", "cpu_ms/tri", "nodes/tri", "us/node",
                "entries", "median", "p99", "unbounded", "missing");
    if (!sum_bounds.empty() && !max_bounds.empty()) {
        // The tail of the sum splat: paths at or above its p99 of bound / true, with the
        // factor the sum over certified sub-domains adds to the max-only bound of the
        // same (cell, triangle), and the max-only bound / true of those paths.
        std::vector<double> sum_ratio;
        for (std::size_t k = 0; k < paths.size(); ++k)
            if (std::isfinite(sum_bounds[k]) && std::isfinite(max_bounds[k]))
                sum_ratio.push_back(sum_bounds[k] / paths[k].irradiance.value);
        const double p99 = percentile(sum_ratio, 0.99);
        std::vector<double> factor, max_ratio, all_factor;
        for (std::size_t k = 0; k < paths.size(); ++k) {
            if (!std::isfinite(sum_bounds[k]) || !std::isfinite(max_bounds[k]))
                continue;
            all_factor.push_back(sum_bounds[k] / max_bounds[k]);
            if (sum_bounds[k] / paths[k].irradiance.value < p99)
                continue;
            factor.push_back(sum_bounds[k] / max_bounds[k]);
            max_ratio.push_back(max_bounds[k] / paths[k].irradiance.value);
        }
        const auto above = [](const std::vector<double>& v, double x) {
            return 100.0 * static_cast<double>(std::count_if(
                               v.begin(), v.end(), [x](double f) { return f > x; })) /
                   static_cast<double>(std::max<std::size_t>(v.size(), 1));
        };
        std::printf("tail: %zu paths at sum bound/true >= p99 %.3f: sum/max bound median "
                    "%.3f, p90 %.3f, > 1.5 in %.1f %%; their max-only bound/true median "
                    "%.3f. All %zu paths: sum/max > 1.01 in %.1f %%, > 1.5 in %.1f %%\n",
                    factor.size(), p99, percentile(factor, 0.5), percentile(factor, 0.9),
                    above(factor, 1.5), percentile(max_ratio, 0.5), all_factor.size(),
                    above(all_factor, 1.01), above(all_factor, 1.5));
    }
    FILE* csv = csv_path.empty() ? nullptr : std::fopen(csv_path.c_str(), "a");
    for (const Run& r : runs) {
        const double tris = static_cast<double>(std::max<std::size_t>(r.report.triangles, 1));
        const double nodes = static_cast<double>(r.report.stats.nodes);
        const double cpu_ms = 1e3 * r.report.triangle_seconds / tris;
        std::printf("%-4s %7d %9.2f %10.3f %10.3f %11.1f %9.2f %10zu %9.3f %9.3f %9zu %9zu\n",
                    r.mode.c_str(), r.threads, r.report.seconds, cpu_ms,
                    1e3 * r.report.triangle_cpu_seconds / tris, nodes / tris,
                    1e6 * r.report.triangle_seconds / nodes, r.entries, r.median, r.p99,
                    r.unbounded, r.violations);
        if (csv)
            std::fprintf(csv, "%s,%s,%d,%.4f,%.4f,%.2f,%.3f,%zu,%.5f,%.5f,%zu,%zu,%zu,%zu\n",
                         scene_path.c_str(), r.mode.c_str(), r.threads, r.report.seconds,
                         cpu_ms, nodes / tris, 1e6 * r.report.triangle_seconds / nodes,
                         r.entries, r.median, r.p99, r.samples, r.unbounded, r.violations,
                         r.report.triangles);
    }
    if (csv)
        std::fclose(csv);
    std::printf("ms/tri = summed per-triangle bounding time / triangles (wall clock per "
                "triangle); cpu_ms/tri = the same on the thread CPU clock (not inflated by "
                "other processes); median, p99 = bound / true irradiance over reliable "
                "paths; missing = paths whose (cell, triangle) entry is absent or below the "
                "true value\n");
    for (const Run& r : runs)
        if (r.mode == "sum" && r.violations > 0)
            return 3;
    return 0;
}

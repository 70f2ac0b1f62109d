// SPDX-License-Identifier: Apache-2.0
// caustics-solve-compare: the fast exact solver against the rigorous interval search on
// many lookups (issue 10, item 3): seeded random lookups on each mesh given, or the
// solves recorded by `caustics-render --record-solves FILE`. Exit status 1 when any
// solve differs (path count, (u, v) beyond 1e-7, irradiance beyond 1e-9 relative).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/scene/obj_loader.h"
#include "common/solve/solve_record.h"
#include "tests/support/solver_comparison.h"

namespace {

using namespace caustics;

constexpr const char* k_usage = R"(usage: caustics-solve-compare [--lookups N] [--seed S]
                              [--records FILE]... [MESH.obj]...

Solves the same tuples with the fast method (SolveOptions::method fast, the renderer's)
and the rigorous interval search alone, and compares their paths: count, (u, v) within
1e-7, irradiance within 1e-9 relative. Per MESH.obj: N seeded random lookups (a light
above the mesh, x2 on a traced reflected or refracted ray, on it or 1e-3 / 1e-2 of the
mesh size off it; tuples: the traced triangle, its 4 file-order neighbours, one random
one). Per --records FILE: every recorded solve. Exit status 1 on any difference.

  --lookups N     random lookups per mesh (default 100000)
  --seed S        seed of the first mesh (the next ones S + 1, ...; default 1)
  --records FILE  also compare the solves of a --record-solves file
  -h, --help      show this help
)";

bool print(const std::string& name, const testing::ComparisonReport& r) {
    std::printf(
        "%-22s %8zu lookups %9zu solves  paths fast %7zu rigorous %7zu  "
        "mismatched %zu  max |duv| %.1e  max rel dE %.1e  work cap %zu  "
        "(fast: %zu cone-excluded, %zu certified, %zu searched)\n",
        name.c_str(), r.lookups, r.solves, r.paths_fast, r.paths_rigorous, r.mismatched_solves,
        r.max_uv_difference, r.max_irradiance_rel_difference, r.work_exceeded, r.cone_excluded,
        r.certified, r.searched);
    for (const std::string& m : r.first_mismatches)
        std::printf("  mismatch: %s\n", m.c_str());
    std::fflush(stdout);
    return r.mismatched_solves == 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::size_t lookups = 100000;
    unsigned long long seed = 1;
    std::vector<std::string> meshes, records;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "-h" || arg == "--help") {
            std::fputs(k_usage, stdout);
            return 0;
        }
        const bool has_value = i + 1 < argc;
        if (arg == "--lookups" && has_value) {
            const long long n = std::atoll(argv[++i]);
            if (n < 1 || n > 100000000) {
                std::fprintf(stderr, "caustics-solve-compare: --lookups expects 1..1e8\n");
                return 2;
            }
            lookups = static_cast<std::size_t>(n);
        } else if (arg == "--seed" && has_value) {
            seed = std::strtoull(argv[++i], nullptr, 10);
        } else if (arg == "--records" && has_value) {
            records.emplace_back(argv[++i]);
        } else if (arg.rfind("-", 0) != 0) {
            meshes.push_back(arg);
        } else {
            std::fprintf(stderr, "caustics-solve-compare: unexpected argument '%s'\n%s",
                         arg.c_str(), k_usage);
            return 2;
        }
    }
    if (meshes.empty() && records.empty()) {
        std::fprintf(stderr, "caustics-solve-compare: no mesh or record file given\n%s",
                     k_usage);
        return 2;
    }
    bool all_same = true;
    for (std::size_t m = 0; m < meshes.size(); ++m) {
        auto mesh = scene::load_obj(meshes[m]);
        if (!mesh) {
            std::fprintf(stderr, "caustics-solve-compare: %s: %s\n", meshes[m].c_str(),
                         mesh.error().message.c_str());
            return 1;
        }
        const auto r = testing::compare_on_random_lookups(*mesh, lookups, seed + m);
        const std::string base = meshes[m].substr(meshes[m].find_last_of('/') + 1);
        all_same = print(base, r) && all_same;
    }
    for (const std::string& path : records) {
        auto file = solve::read_solve_records(path);
        if (!file) {
            std::fprintf(stderr, "caustics-solve-compare: %s\n", file.error().message.c_str());
            return 1;
        }
        testing::ComparisonReport r;
        r.lookups = file->lookups;
        for (const solve::SolveRecord& rec : file->records)
            testing::compare_solve(rec, {}, r);
        all_same = print(path.substr(path.find_last_of('/') + 1), r) && all_same;
    }
    return all_same ? 0 : 1;
}

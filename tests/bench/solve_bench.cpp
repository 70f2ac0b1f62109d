// SPDX-License-Identifier: Apache-2.0
// caustics-solve-bench: replays the exact-solver calls a render recorded
// (caustics-render --record-solves FILE) on one thread and prints, per chain, the time
// per solve split into solves that found a path and solves that found none (issue 10).
// A measurement, never a test: the smoke test only checks that it runs.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/solve/solve_record.h"
#include "common/solve/specular_solve.h"

namespace {

using namespace caustics;

constexpr const char* k_usage = R"(usage: caustics-solve-bench FILE [--repeat R] [--rigorous]
                           [--limit N]

Replays the exact-solver calls recorded by `caustics-render SCENE --record-solves FILE`
(real camera lookups of a bounded render) on one thread, and prints per chain: solves,
solves per lookup, paths found, boxes examined per solve, and microseconds per solve
(median, p90, mean), split into solves that found a path and solves that found none.

  --repeat R   time each solve R times and keep the fastest (default 3: less noise on
               a shared machine)
  --rigorous   time the rigorous interval search alone (SolveOptions::method rigorous;
               the default is the fast method, which falls back to it)
  --limit N    replay only the first N recorded solves (e.g. under callgrind)
  -h, --help   show this help
)";

struct Timed {
    double micros = 0.0;
    std::size_t paths = 0;
    std::size_t boxes = 0;
};

double quantile(std::vector<double> v, double q) {
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

enum class Which { all, found, none };

void print_group(const char* chain, const char* what, const std::vector<Timed>& all,
                 Which which) {
    std::vector<double> us;
    double sum = 0.0, boxes = 0.0;
    for (const Timed& t : all)
        if (which == Which::all || (t.paths > 0) == (which == Which::found)) {
            us.push_back(t.micros);
            sum += t.micros;
            boxes += static_cast<double>(t.boxes);
        }
    if (us.empty()) {
        std::printf("%-5s %-10s %8d %10s %10s %10s %8s\n", chain, what, 0, "-", "-", "-", "-");
        return;
    }
    const double n = static_cast<double>(us.size());
    std::printf("%-5s %-10s %8zu %10.2f %10.2f %10.2f %8.1f\n", chain, what, us.size(),
                quantile(us, 0.5), quantile(us, 0.9), sum / n, boxes / n);
}

}  // namespace

int main(int argc, char** argv) {
    std::string path;
    int repeat = 3;
    solve::SolveMethod method = solve::SolveMethod::fast;
    std::size_t limit = static_cast<std::size_t>(-1);
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "-h" || arg == "--help") {
            std::fputs(k_usage, stdout);
            return 0;
        } else if (arg == "--repeat" && i + 1 < argc) {
            repeat = std::atoi(argv[++i]);
            if (repeat < 1 || repeat > 1000) {
                std::fprintf(stderr, "caustics-solve-bench: --repeat expects 1..1000\n");
                return 2;
            }
        } else if (arg == "--limit" && i + 1 < argc) {
            const long long n = std::atoll(argv[++i]);
            if (n < 1) {
                std::fprintf(stderr, "caustics-solve-bench: --limit expects N >= 1\n");
                return 2;
            }
            limit = static_cast<std::size_t>(n);
        } else if (arg == "--rigorous") {
            method = solve::SolveMethod::rigorous;
        } else if (path.empty() && arg.rfind("-", 0) != 0) {
            path = arg;
        } else {
            std::fprintf(stderr, "caustics-solve-bench: unexpected argument '%s'\n%s",
                         arg.c_str(), k_usage);
            return 2;
        }
    }
    if (path.empty()) {
        std::fprintf(stderr, "caustics-solve-bench: no record file given\n%s", k_usage);
        return 2;
    }
    auto file = solve::read_solve_records(path);
    if (!file) {
        std::fprintf(stderr, "caustics-solve-bench: %s\n", file.error().message.c_str());
        return 1;
    }
    std::vector<Timed> by_chain[2];
    std::size_t paths[2] = {0, 0};
    solve::SolveStats totals;
    if (file->records.size() > limit)
        file->records.resize(limit);
    for (const solve::SolveRecord& r : file->records) {
        solve::SolveOptions opt;
        opt.receiver_normal = r.receiver_normal;
        opt.method = method;
        Timed t;
        t.micros = 1e300;
        for (int k = 0; k < repeat; ++k) {
            const auto start = std::chrono::steady_clock::now();
            const solve::SolveResult s =
                solve::solve_paths_with_stats(r.tri, r.light, r.x2, r.event, r.ior, opt);
            const auto end = std::chrono::steady_clock::now();
            t.micros = std::min(
                t.micros, std::chrono::duration<double, std::micro>(end - start).count());
            t.paths = s.paths.size();
            t.boxes = s.stats.boxes;
            if (k == 0) {
                totals.cone_excluded += s.stats.cone_excluded;
                totals.certified += s.stats.certified;
                totals.searched += s.stats.searched;
            }
        }
        const int c = r.event == solve::Event::reflection ? 0 : 1;
        paths[c] += t.paths;
        by_chain[c].push_back(t);
    }
    std::printf("%s: %zu solves of %llu lookups, 1 thread, fastest of %d runs each, %s "
                "method\n",
                path.c_str(), file->records.size(),
                static_cast<unsigned long long>(file->lookups), repeat,
                method == solve::SolveMethod::fast ? "fast" : "rigorous");
    if (method == solve::SolveMethod::fast)
        std::printf("sub-problems: %zu excluded by cones, %zu certified unique roots, %zu "
                    "interval searches\n",
                    totals.cone_excluded, totals.certified, totals.searched);
    std::printf("%-5s %-10s %8s %10s %10s %10s %8s\n", "chain", "solves", "count",
                "median us", "p90 us", "mean us", "boxes");
    const char* names[2] = {"R", "T"};
    for (int c = 0; c < 2; ++c) {
        if (by_chain[c].empty())
            continue;
        print_group(names[c], "all", by_chain[c], Which::all);
        print_group(names[c], "found", by_chain[c], Which::found);
        print_group(names[c], "none", by_chain[c], Which::none);
        std::printf("%-5s %zu solves per %llu lookups = %.2f per lookup, %zu paths found\n",
                    names[c], by_chain[c].size(),
                    static_cast<unsigned long long>(file->lookups),
                    file->lookups ? static_cast<double>(by_chain[c].size()) /
                                        static_cast<double>(file->lookups)
                                  : 0.0,
                    paths[c]);
    }
    return 0;
}

// SPDX-License-Identifier: Apache-2.0
// Times the two-bounce pair pruning (bounds::candidate_pairs) on a glass mesh in the
// Slab set-up of ALGORITHM-two-bounce §9.2 (light (1, 2, -2), receiver the floor y = 0,
// x, z in [-3, 3]); prints the pairs left after each stage, wall and process CPU seconds
// and the load average. A measurement, never a timed test.
//   caustics-pair-bench MESH.obj [--chain TT|RR|RT|TR] [--ior X] [--threads N] [--reps N]
//                       [--direction-depth D] [--receiver-depth D] [--domain-depth D]
//                       [--second-domain-depth D]
// RT/TR/RR use the mesh at both vertices with the R vertex taken as a conductor.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include "common/bounds/chain_polynomials.h"
#include "common/bounds/pair_candidates.h"
#include "common/scene/obj_loader.h"

namespace {

using namespace caustics;

double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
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
                 "usage: caustics-pair-bench MESH.obj [--chain TT|RR|RT|TR] [--ior X] "
                 "[--threads N] [--reps N] [--direction-depth D] [--receiver-depth D] "
                 "[--domain-depth D] [--second-domain-depth D]\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2)
        return usage();
    std::string path, chain_name = "TT";
    double ior = 1.5;
    int reps = 3;
    bounds::PairOptions options;
    for (int k = 1; k < argc; ++k) {
        const std::string arg = argv[k];
        auto value = [&]() -> std::string {
            if (k + 1 >= argc) {
                std::fprintf(stderr, "caustics-pair-bench: %s needs a value\n", arg.c_str());
                std::exit(2);
            }
            return argv[++k];
        };
        if (arg == "--chain")
            chain_name = value();
        else if (arg == "--ior")
            ior = std::atof(value().c_str());
        else if (arg == "--threads")
            options.threads = std::atoi(value().c_str());
        else if (arg == "--reps")
            reps = std::atoi(value().c_str());
        else if (arg == "--direction-depth")
            options.direction_depth = std::atoi(value().c_str());
        else if (arg == "--receiver-depth")
            options.receiver_depth = std::atoi(value().c_str());
        else if (arg == "--domain-depth")
            options.domain_depth = std::atoi(value().c_str());
        else if (arg == "--second-domain-depth")
            options.second_domain_depth = std::atoi(value().c_str());
        else if (arg == "-h" || arg == "--help")
            return usage(), 0;
        else if (!arg.empty() && arg[0] != '-' && path.empty())
            path = arg;
        else
            return usage();
    }
    const auto chain = scene::parse_chain(chain_name);
    if (path.empty() || !chain || reps < 1 || !(ior > 0.0))
        return usage();
    auto mesh = scene::load_obj(path);
    if (!mesh) {
        std::fprintf(stderr, "caustics-pair-bench: %s\n", mesh.error().message.c_str());
        return 1;
    }
    std::vector<bounds::SpecularTriangle> tris;
    for (std::size_t t = 0; t < mesh->triangle_count(); ++t)
        if (!mesh->is_degenerate(t))
            tris.push_back(bounds::specular_triangle_of(*mesh, t));
    const std::vector<double> iors(tris.size(), ior);
    const Vec3 light(1.0, 2.0, -2.0);
    const geometry::Receiver floor{Vec3(-3.0, 0.0, -3.0), Vec3(0.0, 0.0, 6.0),
                                   Vec3(6.0, 0.0, 0.0)};
    std::printf("%s: %zu triangles, chain %s, ior %.3f, threads %d, load average %s\n",
                path.c_str(), tris.size(), chain_name.c_str(), ior, options.threads,
                load_average().c_str());
    for (int r = 0; r < reps; ++r) {
        bounds::PairStageCounts c;
        const double cpu0 = cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        const auto pairs =
            bounds::candidate_pairs(*chain, tris, iors, tris, iors, light, floor, options, &c);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double cpu = cpu_seconds() - cpu0;
        std::printf(
            "rep %d: all %llu distinct %llu facing %llu direction %llu sides %llu "
            "half_vector %llu domain %llu | %zu pairs, wall %.3f s, cpu %.3f s\n",
            r, static_cast<unsigned long long>(c.all),
            static_cast<unsigned long long>(c.distinct),
            static_cast<unsigned long long>(c.facing),
            static_cast<unsigned long long>(c.direction),
            static_cast<unsigned long long>(c.sides),
            static_cast<unsigned long long>(c.half_vector),
            static_cast<unsigned long long>(c.domain), pairs.size(), wall, cpu);
    }
    std::printf("load average after: %s\n", load_average().c_str());
    return 0;
}

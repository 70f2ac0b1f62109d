// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/pair_table_compute.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <string>

#include "common/table/table_builder.h"
#include "common/util/parallel.h"
#include "common/util/progress.h"

namespace caustics::bounds {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double thread_cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

scene::MaterialType kind_of_letter(char letter) {
    return letter == 'R' ? scene::MaterialType::conductor : scene::MaterialType::dielectric;
}

}  // namespace

ChainSide chain_side(const TablePlan& plan, std::span<const geometry::Mesh* const> meshes,
                     int vertex) {
    const std::string_view name = scene::chain_name(plan.chain);
    const scene::MaterialType want = kind_of_letter(name[static_cast<std::size_t>(vertex)]);
    ChainSide side;
    std::uint32_t offset = 0;
    for (std::size_t k = 0; k < plan.objects.size(); ++k) {
        const geometry::Mesh& mesh = *meshes[k];
        const auto count = static_cast<std::uint32_t>(mesh.triangle_count());
        if (plan.objects[k].material.type == want)
            for (std::uint32_t t = 0; t < count; ++t) {
                if (mesh.is_degenerate(t))
                    continue;
                side.triangles.push_back(specular_triangle_of(mesh, t));
                side.ior.push_back(plan.objects[k].material.ior);
                side.tuple.push_back(offset + t);
            }
        offset += count;
    }
    return side;
}

table::Table compute_pair_table(const TablePlan& plan,
                                std::span<const geometry::Mesh* const> meshes,
                                const ComputeOptions& options, TableReport* report) {
    const auto start = std::chrono::steady_clock::now();
    const TableSpec spec = spec_of(plan);
    const int res = plan.grid_resolution;
    table::TableBuilder builder(table_header_of(plan, meshes));
    const Vec3 light = plan.light_position;
    const geometry::Receiver& receiver = plan.receiver.quad;
    TableReport local;
    TableReport& r = report ? *report : local;
    r = TableReport{};
    r.spec = spec;
    r.two_bounce = true;

    // Vertex sides and the candidate ordered pairs (sound pruning, counts per stage).
    const ChainSide first = chain_side(plan, meshes, 0);
    const ChainSide second = chain_side(plan, meshes, 1);
    std::size_t triangles = 0;  // non-degenerate triangles of the plan's objects
    for (const geometry::Mesh* mesh : meshes)
        for (std::size_t t = 0; t < mesh->triangle_count(); ++t)
            triangles += mesh->is_degenerate(t) ? 0 : 1;
    r.triangles = triangles;
    const auto candidates_start = std::chrono::steady_clock::now();
    const int threads = options.threads > 0 ? options.threads : default_thread_count();
    PairOptions pair_options;
    pair_options.threads = threads;
    // A one-sided receiver takes light on its front only (the key holds the side).
    pair_options.receiver_two_sided = plan.receiver.two_sided;
    // Sound pruning (self pairs skipped), counts per stage.
    const std::vector<TrianglePair> pairs =
        candidate_pairs(plan.chain, first.triangles, first.ior, second.triangles, second.ior,
                        light, receiver, pair_options, &r.pair_stages);
    r.candidate_seconds = seconds_since(candidates_start);
    r.pairs = pairs.size();

    const std::size_t scratch = 16 * static_cast<std::size_t>(res) * static_cast<std::size_t>(res);
    const auto memory_workers =
        static_cast<int>(std::clamp<std::size_t>(k_max_scratch_bytes / scratch, 1, 1 << 20));
    const int workers = std::max(
        1, std::min({threads, static_cast<int>(std::max<std::size_t>(pairs.size(), 1)),
                     memory_workers}));
    struct alignas(128) Worker {
        table::TableShard shard;
        PairStats stats;
        double busy = 0.0;
        double busy_cpu = 0.0;
    };
    std::vector<Worker> worker_state;
    worker_state.reserve(static_cast<std::size_t>(workers));
    for (int w = 0; w < workers; ++w)
        worker_state.push_back(Worker{builder.make_shard(), {}, 0.0, 0.0});
    const std::string label = "bounds " + std::string(scene::chain_name(spec.chain)) +
                              " light " + std::to_string(spec.light) + " receiver " +
                              std::to_string(spec.receiver) + " (pairs)";
    ProgressBar bar(label, pairs.size(), options.progress);
    std::atomic<std::size_t> pairs_done{0};
    const double triangles_per_pair =
        pairs.empty() ? 0.0 : static_cast<double>(triangles) / static_cast<double>(pairs.size());
    parallel_for(pairs.size(), workers, [&](std::size_t k, int w) {
        const auto t0 = std::chrono::steady_clock::now();
        const double cpu0 = thread_cpu_seconds();
        const TrianglePair& pair = pairs[k];
        PairJob job;
        job.first = first.triangles[pair.first];
        job.second = second.triangles[pair.second];
        job.chain = plan.chain;
        job.ior1 = first.ior[pair.first];
        job.ior2 = second.ior[pair.second];
        job.receiver_one_sided = !plan.receiver.two_sided;
        Worker& ws = worker_state[static_cast<std::size_t>(w)];
        const std::vector<CellBound> cells =
            options.max_only ? bound_pair_max_only(job, light, receiver, res, plan.params, &ws.stats)
                             : bound_pair(job, light, receiver, res, plan.params, &ws.stats);
        const std::uint32_t t1 = first.tuple[pair.first], t2 = second.tuple[pair.second];
        for (const CellBound& c : cells)
            ws.shard.add(static_cast<std::uint32_t>(c.i), static_cast<std::uint32_t>(c.j), t1,
                         t2, c.bound);
        ws.busy += seconds_since(t0);
        ws.busy_cpu += thread_cpu_seconds() - cpu0;
        bar.advance();
        const std::size_t done = pairs_done.fetch_add(1) + 1;
        if (options.on_progress)
            options.on_progress(
                std::min(triangles, static_cast<std::size_t>(static_cast<double>(done) *
                                                             triangles_per_pair)),
                triangles);
    });
    bar.finish();
    for (int w = 0; w < workers; ++w) {
        Worker& ws = worker_state[static_cast<std::size_t>(w)];
        builder.merge(std::move(ws.shard));
        r.pair_stats += ws.stats;
        r.triangle_seconds += ws.busy;
        r.triangle_cpu_seconds += ws.busy_cpu;
    }
    table::Table table = builder.finalize(static_cast<unsigned>(threads));
    r.seconds = seconds_since(start);
    return table;
}

}  // namespace caustics::bounds

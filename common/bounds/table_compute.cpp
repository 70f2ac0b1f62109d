// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/table_compute.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <string>

#include "common/bounds/pair_table_compute.h"
#include "common/table/table_builder.h"
#include "common/util/parallel.h"
#include "common/util/progress.h"

namespace caustics::bounds {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// CPU seconds the calling thread has used.
double thread_cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

table::TableHeader table_header_of(const TablePlan& plan,
                                   std::span<const geometry::Mesh* const> meshes) {
    std::vector<table::TupleObject> objects;
    for (std::size_t k = 0; k < plan.objects.size(); ++k)
        objects.push_back(table::TupleObject{
            plan.objects[k].object_id, static_cast<std::uint32_t>(meshes[k]->triangle_count())});
    table::TableHeader header;
    header.chain = plan.chain;
    header.light = plan.light_index;
    header.receiver = plan.receiver.index;
    header.res = static_cast<std::uint32_t>(plan.grid_resolution);
    header.tuples = table::TupleSpace(objects);
    header.parameters = header_parameters_text(plan);
    header.key = plan.key;
    return header;
}

table::Table compute_table(const TablePlan& plan, std::span<const geometry::Mesh* const> meshes,
                           const ComputeOptions& options, TableReport* report) {
    if (table::is_two_bounce(plan.chain))
        return compute_pair_table(plan, meshes, options, report);
    const auto start = std::chrono::steady_clock::now();
    const TableSpec spec = spec_of(plan);
    const BoundParams& params = plan.params;
    const int res = plan.grid_resolution;
    // The tuple space: every specular object of the chain, all triangle ids.
    struct Item {
        std::size_t object;  // index into plan.objects
        std::uint32_t triangle;
        std::uint32_t tuple;
    };
    std::vector<Item> items;
    std::uint32_t offset = 0;
    for (std::size_t k = 0; k < plan.objects.size(); ++k) {
        const geometry::Mesh& mesh = *meshes[k];
        const auto count = static_cast<std::uint32_t>(mesh.triangle_count());
        for (std::uint32_t t = 0; t < count; ++t)
            if (!mesh.is_degenerate(t))
                items.push_back(Item{k, t, offset + t});
        offset += count;
    }
    table::TableBuilder builder(table_header_of(plan, meshes));

    const Vec3 light = plan.light_position;
    const auto& receiver = plan.receiver.quad;
    const int threads = options.threads > 0 ? options.threads : default_thread_count();
    const std::size_t scratch = 16 * static_cast<std::size_t>(res) * static_cast<std::size_t>(res);
    const auto memory_workers =
        static_cast<int>(std::clamp<std::size_t>(k_max_scratch_bytes / scratch, 1, 1 << 20));
    const int workers = std::max(
        1, std::min({threads, static_cast<int>(items.size()), memory_workers}));
    // Per-worker state, each on its own cache lines (no false sharing between workers).
    struct alignas(128) Worker {
        table::TableShard shard;
        TriangleStats stats;
        double busy = 0.0;
        double busy_cpu = 0.0;
    };
    std::vector<Worker> worker_state;
    worker_state.reserve(static_cast<std::size_t>(workers));
    for (int w = 0; w < workers; ++w)
        worker_state.push_back(Worker{builder.make_shard(), {}, 0.0, 0.0});
    const std::string label = "bounds " + std::string(scene::chain_name(spec.chain)) +
                              " light " + std::to_string(spec.light) + " receiver " +
                              std::to_string(spec.receiver);
    ProgressBar bar(label, items.size(), options.progress);
    std::atomic<std::size_t> triangles_done{0};
    parallel_for(items.size(), workers, [&](std::size_t k, int w) {
        const auto t0 = std::chrono::steady_clock::now();
        const double cpu0 = thread_cpu_seconds();
        const Item& item = items[k];
        const geometry::Mesh& mesh = *meshes[item.object];
        TriangleJob job;
        job.triangle = specular_triangle_of(mesh, item.triangle);
        job.chain = spec.chain;
        job.ior = plan.objects[item.object].material.ior;
        Worker& ws = worker_state[static_cast<std::size_t>(w)];
        auto& st = ws.stats;
        const std::vector<CellBound> cells =
            options.max_only
                ? bound_triangle_max_only(job, light, receiver, res, params, &st)
                : bound_triangle(job, light, receiver, res, params, &st);
        auto& shard = ws.shard;
        for (const CellBound& c : cells)
            shard.add(static_cast<std::uint32_t>(c.i), static_cast<std::uint32_t>(c.j),
                      item.tuple, c.bound);
        ws.busy += seconds_since(t0);
        ws.busy_cpu += thread_cpu_seconds() - cpu0;
        bar.advance();
        if (options.on_progress)
            options.on_progress(triangles_done.fetch_add(1) + 1, items.size());
    });
    bar.finish();
    TableReport local;
    TableReport& r = report ? *report : local;
    r.spec = spec;
    r.triangles = items.size();
    for (int w = 0; w < workers; ++w) {
        Worker& ws = worker_state[static_cast<std::size_t>(w)];
        builder.merge(std::move(ws.shard));
        r.stats += ws.stats;
        r.triangle_seconds += ws.busy;
        r.triangle_cpu_seconds += ws.busy_cpu;
    }
    table::Table table = builder.finalize(static_cast<unsigned>(threads));
    r.seconds = seconds_since(start);
    return table;
}

std::vector<const geometry::Mesh*> plan_meshes(const scene::Scene& scene, const TablePlan& plan) {
    std::vector<const geometry::Mesh*> out;
    out.reserve(plan.objects.size());
    for (const PlanObject& o : plan.objects)
        out.push_back(&scene.mesh_of(o.object_id));
    return out;
}

table::Table compute_table(const scene::Scene& scene, const TableSpec& spec,
                           const BoundParams& params, const ComputeOptions& options,
                           TableReport* report) {
    const TablePlan plan = plan_table(scene, spec, params);
    return compute_table(plan, plan_meshes(scene, plan), options, report);
}

std::size_t planned_table_count(const scene::Scene& scene) {
    return table_chains(scene, nullptr).size() * scene.lights.size() * scene.receivers.size();
}

Result<void> check_table_sizes(const scene::Scene& scene) {
    const int res = scene.caustics.grid_resolution;
    const std::string where = scene.display_name + ": caustics.grid_resolution: ";
    if (res > k_max_bounds_res)
        return fail(ErrorCode::invalid_argument,
                    where + std::to_string(res) + " exceeds the bounder's limit of " +
                        std::to_string(k_max_bounds_res));
    const std::size_t tables = planned_table_count(scene);
    const std::int64_t cells = static_cast<std::int64_t>(tables) * res * res;
    if (cells > k_max_table_cells)
        return fail(ErrorCode::invalid_argument,
                    where + std::to_string(tables) + " tables (chains x " +
                        std::to_string(scene.lights.size()) + " lights x " +
                        std::to_string(scene.receivers.size()) + " receivers) x " +
                        std::to_string(res) + "^2 = " + std::to_string(cells) +
                        " cells exceed the limit of " + std::to_string(k_max_table_cells) +
                        " (2^28: 8 bytes of cell offsets each, 2 GiB); lower the resolution "
                        "or split the scene");
    return {};
}

Result<ComputeResult> compute_tables(const scene::Scene& scene, const ComputeOptions& options) {
    CAUSTICS_TRY(check_table_sizes(scene));
    const ScenePlan plan = plan_tables(scene);
    ComputeResult out;
    out.skipped = plan.skipped;
    for (const TablePlan& table : plan.tables) {
        TableReport report;
        out.tables.push_back(compute_table(table, plan_meshes(scene, table), options, &report));
        out.reports.push_back(report);
    }
    return out;
}

}  // namespace caustics::bounds

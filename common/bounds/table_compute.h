// SPDX-License-Identifier: Apache-2.0
// Computes the bound tables a scene calls for: every (light, receiver, chain), in parallel
// over triangles (one-bounce chains) or candidate triangle pairs (two-bounce chains,
// pair_table_compute.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "common/bounds/pair_bounder.h"
#include "common/bounds/pair_candidates.h"
#include "common/bounds/table_key.h"
#include "common/bounds/table_plan.h"
#include "common/bounds/triangle_bounder.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::bounds {

struct ComputeOptions {
    int threads = 0;        // 0: all cores
    bool progress = true;   // progress bar on a terminal (stderr)
    bool max_only = false;  // the reference's one-path splat (measurements only)
    // Called after each triangle with (triangles done, total), from the worker threads
    // (concurrently: it must be thread-safe; `done` values may arrive out of order).
    // Two-bounce tables call it after each pair, in triangle units (pair_table_compute.h).
    std::function<void(std::size_t done, std::size_t total)> on_progress;
};

// What computing one table cost and produced.
struct TableReport {
    TableSpec spec;
    std::size_t triangles = 0;  // non-degenerate triangles bounded (of the plan's objects)
    TriangleStats stats;        // one-bounce tables
    // Two-bounce tables: the candidate pairs at each pruning stage, the pairs bounded
    // (candidates less self pairs), what their subdivisions did, and the candidate
    // search's wall time (not in triangle_seconds).
    bool two_bounce = false;
    PairStageCounts pair_stages;
    std::size_t pairs = 0;
    PairStats pair_stats;
    double candidate_seconds = 0.0;
    double seconds = 0.0;       // wall time, bounding + finalize
    double triangle_seconds = 0.0;  // summed per-triangle (per-pair) time of the bounding (wall)
    // The same on the workers' thread CPU clocks: not inflated by other processes.
    double triangle_cpu_seconds = 0.0;
};

struct ComputeResult {
    std::vector<table::Table> tables;
    std::vector<TableReport> reports;  // reports[k] describes tables[k]
    std::vector<std::string> skipped;  // chains called for but not computed, with reason
};

// Returns the tables of plan_tables(scene), in its order; its skipped chains are listed
// in `skipped`. Fails (invalid_argument) as check_table_sizes.
Result<ComputeResult> compute_tables(const scene::Scene& scene, const ComputeOptions& options);

// Computes the table of `plan` (the building block of compute_tables and of the server's
// jobs): meshes[k] is the world-space mesh of plan.objects[k] (hashing to its
// mesh_hash). The header carries plan.key.
table::Table compute_table(const TablePlan& plan, std::span<const geometry::Mesh* const> meshes,
                           const ComputeOptions& options, TableReport* report);

// The same for plan_table(scene, spec, params) with the scene's meshes.
table::Table compute_table(const scene::Scene& scene, const TableSpec& spec,
                           const BoundParams& params, const ComputeOptions& options,
                           TableReport* report);

// Returns the header of the table of `plan` (no entries): its tuple space holds every
// object of plan.objects with all its triangle ids, in object order.
table::TableHeader table_header_of(const TablePlan& plan,
                                   std::span<const geometry::Mesh* const> meshes);

// Returns the meshes of the plan's objects in `scene` (for compute_table).
std::vector<const geometry::Mesh*> plan_meshes(const scene::Scene& scene, const TablePlan& plan);

// The splat grids of all workers of one table together stay within this: compute_table
// runs at most max(1, k_max_scratch_bytes / (16 res^2)) workers (16 at res 4096), so
// --threads does not multiply the memory (tables do not depend on the thread count).
inline constexpr std::size_t k_max_scratch_bytes = std::size_t{4} << 30;
// Most cells of all the tables of a scene together (one-bounce chains x lights x
// receivers x res^2): a table keeps 8 bytes of cell offsets per cell before any entry,
// and a render holds all its tables, so 2^28 cells are 2 GiB of offsets.
inline constexpr std::int64_t k_max_table_cells = std::int64_t{1} << 28;

// Returns the number of tables plan_tables(scene) holds (table_chains x lights x
// receivers), without hashing any mesh.
std::size_t planned_table_count(const scene::Scene& scene);
// Fails (invalid_argument, "SCENE: caustics.grid_resolution: ...") when the resolution
// exceeds k_max_bounds_res or the planned tables exceed k_max_table_cells. Called by
// compute_tables and by caustics-render before it asks for tables.
Result<void> check_table_sizes(const scene::Scene& scene);

}  // namespace caustics::bounds

// SPDX-License-Identifier: Apache-2.0
#include "server/store/statistic.h"

namespace caustics::store {
namespace {

using S = Statistic;

// One row per id in id order; a retired row keeps its id forever (ccache's rule).
constexpr StatisticInfo k_statistics[] = {
    {S::table_hit, "table_hit", "table requests answered from the store"},
    {S::table_miss, "table_miss", "table requests that found no valid table"},
    {S::table_computed, "table_computed", "tables computed by precompute jobs"},
    {S::bytes_served, "bytes_served", "table payload bytes sent to clients"},
    {S::store_corrupt_entry, "store_corrupt_entry",
     "stored tables or meshes that failed their checks and were deleted"},
    {S::table_stored, "table_stored", "tables written to the store"},
    {S::table_evicted, "table_evicted", "tables removed by evict"},
    {S::mesh_stored, "mesh_stored", "meshes written to the store"},
    {S::mesh_duplicate, "mesh_duplicate", "mesh uploads of a mesh already stored"},
    {S::mesh_evicted, "mesh_evicted", "meshes removed by evict"},
    {S::job_queued, "job_queued", "precompute jobs created"},
    {S::job_coalesced, "job_coalesced", "precompute requests joined to a running job"},
    {S::job_failed, "job_failed", "precompute jobs that failed"},
    {S::job_restarted, "job_restarted", "interrupted jobs requeued at server start"},
    {S::compute_milliseconds, "compute_milliseconds",
     "wall time spent computing tables (ms)"},
    {S::tables_served, "tables_served", "complete table streams sent to clients"},
};

static_assert(sizeof k_statistics / sizeof *k_statistics == k_max_statistic_id,
              "one description row per statistic id");

constexpr bool rows_in_id_order() {
    std::uint32_t expected = 1;
    for (const StatisticInfo& info : k_statistics)
        if (static_cast<std::uint32_t>(info.id) != expected++)
            return false;
    return true;
}
static_assert(rows_in_id_order(), "k_statistics rows must be in id order, without gaps");

}  // namespace

std::span<const StatisticInfo> statistic_infos() { return k_statistics; }

std::optional<StatisticInfo> statistic_info(std::uint32_t id) {
    if (id < 1 || id > k_max_statistic_id)
        return std::nullopt;
    return k_statistics[id - 1];
}

std::optional<Statistic> statistic_from_name(std::string_view name) {
    for (const StatisticInfo& info : k_statistics)
        if (info.name == name)
            return info.id;
    return std::nullopt;
}

} // namespace caustics::store

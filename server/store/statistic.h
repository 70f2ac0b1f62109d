// SPDX-License-Identifier: Apache-2.0
// Persistent statistics counters of the cache service (STYLE.md "Stats", after ccache).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace caustics::store {

// Counter ids, in storage order. The numeric id is the row id in the `stats` table of the
// DB, so an id is NEVER reused or renumbered: retire a counter by leaving a gap (and
// its k_statistics row with `retired = true`), add new counters at the end.
enum class Statistic : std::uint32_t {
    table_hit = 1,             // server: a table request found a complete table
    table_miss = 2,            // server: a table request found none (or a corrupt one)
    table_computed = 3,        // server: a precompute job finished (table stored)
    bytes_served = 4,          // server: table payload bytes sent to clients
    store_corrupt_entry = 5,   // store: a table or mesh failed its checks and was deleted
    table_stored = 6,          // store: put_table wrote a new or replaced table
    table_evicted = 7,         // store: a table was removed by evict
    mesh_stored = 8,           // store: put_mesh stored a new mesh
    mesh_duplicate = 9,        // store: put_mesh of a mesh already stored (no write)
    mesh_evicted = 10,         // store: a mesh was removed by evict
    job_queued = 11,           // store: enqueue_job created a job
    job_coalesced = 12,        // store: enqueue_job found the key already queued/running
    job_failed = 13,           // store: fail_job marked a job failed
    job_restarted = 14,        // store: recover_jobs requeued an interrupted job
    compute_milliseconds = 15, // server: wall time spent computing tables, ms
    tables_served = 16,        // server: complete table streams sent to clients
};

// Largest id in use; counters are stored in arrays indexed by id (0 unused).
inline constexpr std::uint32_t k_max_statistic_id = 16;

struct StatisticInfo {
    Statistic id;
    std::string_view name;         // snake_case, for --json and logs (never changes)
    std::string_view description;  // one line for humans
    bool retired = false;          // kept only so the id is never reused
};

// Returns the description table: one row per id, in id order.
std::span<const StatisticInfo> statistic_infos();

// Returns the row of `id`, or nullopt for an id that was never assigned.
std::optional<StatisticInfo> statistic_info(std::uint32_t id);

// Returns the counter whose `name` matches, or nullopt.
std::optional<Statistic> statistic_from_name(std::string_view name);

// A snapshot of every counter, indexed by Statistic.
class StatCounters {
  public:
    // Returns the value of `s` (0 if never counted).
    std::int64_t get(Statistic s) const { return m_values[static_cast<std::uint32_t>(s)]; }
    // Sets the value of `s`.
    void set(Statistic s, std::int64_t v) { m_values[static_cast<std::uint32_t>(s)] = v; }
    // Adds `delta` to `s`.
    void add(Statistic s, std::int64_t delta) {
        m_values[static_cast<std::uint32_t>(s)] += delta;
    }

  private:
    std::array<std::int64_t, k_max_statistic_id + 1> m_values{};
};

} // namespace caustics::store

// SPDX-License-Identifier: Apache-2.0
// CacheCore: what the gRPC handlers do, in domain types (no proto, no gRPC): mesh ingest,
// table lookups with hit/miss counting, precompute submission, verified table payloads
// (shared by concurrent streams), listing, inspection, verification and eviction.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/util/result.h"
#include "common/bounds/table_plan.h"
#include "server/jobs/scheduler.h"
#include "server/service/table_summary.h"
#include "server/store/store.h"

namespace caustics::service {

using table::TableKey;

struct CoreOptions {
    jobs::SchedulerOptions scheduler;
    // Verified payloads kept in memory for StreamTable (shared by concurrent streams).
    std::size_t payload_cache_bytes = std::size_t{512} << 20;
    // A cached payload is re-read (re-verified, last_access touched) after this long.
    std::chrono::seconds payload_cache_ttl{30};
    // A hit served from the cache records the use (store::touch_table) at most this often
    // per table; within it, the last_access written (or found recent) still holds to the
    // second. 0 checks on every hit (tests whose store clock jumps).
    std::chrono::milliseconds touch_check_interval{1000};
};

// What RequestPrecompute found or started.
struct RequestOutcome {
    enum class Kind { complete, pending, queue_full, stopping };
    Kind kind = Kind::pending;
    TableKey key{};
    std::string key_description;  // bounds::describe_table_key of the rebuilt scene
    std::uint64_t job_id = 0;     // pending
    bool coalesced = false;       // pending: joined an existing job
};

enum class TableState { absent, pending, complete, failed };

// What GetTableInfo reports.
struct TableStatus {
    TableState state = TableState::absent;
    std::optional<store::TableRecord> record;  // complete
    std::optional<jobs::JobStatus> job;        // pending (or the finished job, if known)
    std::string error;                         // failed
};

using Payload = std::shared_ptr<const std::vector<std::uint8_t>>;

// What InspectTable reports.
struct Inspection {
    store::TableRecord record;
    TableSummary summary;
    std::string spec_json;  // the stored job spec (empty when the job row is gone)
};

// What GetStats reports.
struct StatsSnapshot {
    store::StatCounters counters;
    store::StoreSummary summary;
    std::size_t jobs_running = 0;
    std::size_t jobs_queued = 0;
};

// The outcome of an eviction.
struct EvictOutcome {
    std::vector<TableKey> evicted;
    std::vector<TableKey> skipped;          // unknown keys, or keys with a running job
    std::vector<store::MeshRecord> meshes;  // evicted with them (by age only)
    std::uint64_t bytes = 0;                // tables' and meshes' bytes
};

// A stored mesh and the stored tables that depend on it (ListMeshes).
struct MeshUse {
    store::MeshRecord record;
    std::vector<TableKey> tables;  // in key order; empty for an unused mesh
};

class CacheCore {
  public:
    CacheCore(store::Store& store, CoreOptions options);

    // Restarts interrupted jobs (Scheduler::recover); returns how many.
    Result<std::size_t> recover();

    // Decodes and validates canonical mesh bytes, then stores them. Returns true when
    // stored now, false when already present. Fails invalid_argument for bad bytes or
    // a hash mismatch.
    Result<bool> put_mesh(const scene::MeshHash& hash, std::span<const std::uint8_t> bytes);
    // Returns whether `hash` is stored.
    Result<bool> has_mesh(const scene::MeshHash& hash);
    // Returns the hashes of `hashes` that are not stored, in order.
    Result<std::vector<scene::MeshHash>> missing_meshes(std::span<const scene::MeshHash> h);

    // Derives the plan's key (bounds::table_key, set in the plan), loads its meshes and
    // either finds the table (a hit, verified: a corrupt blob is counted, deleted and
    // becomes a miss) or submits a job (a miss). Fails invalid_argument for a bad plan
    // (bounds::validate_plan) or mesh, or when `expected_key` is
    // given and differs from the derived key (nothing is counted or submitted then), and
    // not_found for a mesh the server lacks.
    Result<RequestOutcome> request_table(bounds::TablePlan plan,
                                         std::optional<TableKey> expected_key = std::nullopt);

    // Returns the state of `key` (reads only rows, not payloads).
    Result<TableStatus> table_status(const TableKey& key);
    // Returns the verified payload of `key` (shared; cached), or nullopt when absent or
    // corrupt (corrupt: counted and deleted by the store). ReadMode::serve records the
    // use (last_access, also when the payload comes from the cache); inspect does not.
    Result<std::optional<Payload>> open_table(const TableKey& key,
                                              store::ReadMode mode = store::ReadMode::serve);
    // Counts a stream's served bytes (and a complete table served when `whole`).
    void count_served(std::uint64_t bytes, bool whole);

    // Returns table rows (optionally of one mesh), newest first, at most `limit` (0: all).
    Result<std::vector<store::TableRecord>> list_tables(std::optional<scene::MeshHash> mesh,
                                                        std::size_t limit);
    // Returns every stored mesh (ordered by hash) with the tables that use it.
    Result<std::vector<MeshUse>> list_meshes();
    // Returns the decoded details of `key`, or nullopt when absent or corrupt.
    Result<std::optional<Inspection>> inspect(const TableKey& key);
    // Verifies `key` (or every table when nullopt); with `evict_corrupt`, failing tables
    // are evicted and counted as corrupt. Fails not_found for an unknown single key.
    Result<std::vector<std::pair<store::VerifyResult, bool>>> verify(
        std::optional<TableKey> key, bool evict_corrupt);
    // Evicts the given keys (or reports them, with dry_run).
    Result<EvictOutcome> evict_keys(std::span<const TableKey> keys, bool dry_run);
    // Evicts tables not accessed for `age_seconds` and the meshes nothing uses then
    // (store::evict_older_than).
    Result<EvictOutcome> evict_older_than(std::int64_t age_seconds, bool dry_run);

    // Returns counters, store totals and job counts.
    Result<StatsSnapshot> stats();

    // Returns the job scheduler (for WatchJob and shutdown).
    jobs::Scheduler& scheduler() { return m_scheduler; }
    // Returns the store this core was built on.
    store::Store& store() { return m_store; }

  private:
    struct CacheEntry {
        Payload payload;
        std::chrono::steady_clock::time_point loaded;
        std::chrono::steady_clock::time_point touch_checked;  // last touch_table call
    };
    void drop_cached(const TableKey& key);

    store::Store& m_store;
    CoreOptions m_options;
    jobs::Scheduler m_scheduler;
    std::mutex m_cache_mutex;
    std::condition_variable m_cache_loaded;
    std::map<TableKey, CacheEntry> m_cache;
    std::map<TableKey, int> m_loading;  // keys being read from the store (single flight)
    std::size_t m_cache_bytes = 0;
};

}  // namespace caustics::service

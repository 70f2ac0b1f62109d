// SPDX-License-Identifier: Apache-2.0
// Store: the persistent cache of the service (DESIGN.md §2, §5) — meshes by content
// hash, sampling tables by cache key, precompute jobs, statistics counters. The only
// implementation is SqliteStore (sqlite_store.h); this header pulls in no SQLite.
//
// Contracts every implementation keeps:
// - Atomicity: every mutating call is one transaction. A crash (kill -9) at any moment
//   leaves either the old state or the complete new one; a table row exists only when
//   its whole payload is stored (a job being computed has a job row, never a table row).
// - Absent != failed: lookups return Result<std::optional<T>>; nullopt is a miss, an
//   Error is an I/O or store failure (ccache Backend::get).
// - A corrupt or future-format table or mesh reads as a miss: it is logged, counted as
//   Statistic::store_corrupt_entry and deleted (when the store is writable), so the
//   caller recomputes (or re-uploads) it.
// - Thread safety: one Store object may be used from any number of threads at once.
// - Times are unix seconds from the store's clock (OpenOptions::clock in SqliteStore).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/scene/effects.h"
#include "common/scene/mesh_hash.h"
#include "common/table/key_text.h"
#include "common/table/table.h"
#include "common/util/result.h"
#include "server/store/statistic.h"

namespace caustics::store {

using scene::MeshHash;
using table::TableKey;

// The one key spelling (common/table/key_text.h), under the names the store's callers use.
using table::key_from_hex;
using table::key_to_hex;

// Returns the triangle count of canonical mesh bytes (common/scene/mesh_hash.h grammar),
// or invalid_argument when the tag, count or total size does not match the grammar.
Result<std::uint64_t> canonical_mesh_triangles(std::span<const std::uint8_t> bytes);

// What is stored about a mesh besides its canonical bytes.
struct MeshRecord {
    MeshHash hash;
    std::uint64_t triangles = 0;  // from the canonical bytes' count
    std::uint64_t bytes = 0;      // canonical byte count
    std::int64_t created_at = 0;  // unix seconds of the first put_mesh

    friend bool operator==(const MeshRecord&, const MeshRecord&) = default;
};

// What is stored about a table besides its serialized payload (table_io.h grammar).
struct TableRecord {
    TableKey key{};                   // cache key (bounds::table_key)
    std::vector<MeshHash> mesh_hashes;  // the chain's specular meshes, in object order
    scene::Chain chain = scene::Chain::R;
    std::uint32_t light = 0;     // light index in the scene
    std::uint32_t receiver = 0;  // receiver index in the scene
    std::uint32_t res = 0;       // res x res cells
    std::string params;          // what was hashed into the key (describe_table_key)
    std::string producer;        // who computed it, e.g. "caustics-server 0.1.0"
    // The fields below are filled by put_table from the payload and the clock; values
    // passed in are ignored.
    std::uint32_t format_version = 0;  // table_io format version of the payload
    std::uint64_t entries = 0;         // table entry count
    std::uint64_t payload_bytes = 0;   // serialized size
    std::uint64_t checksum = 0;        // XXH3-64 (seed 0) of the whole payload
    std::int64_t created_at = 0;       // unix seconds of put_table
    std::int64_t last_access = 0;      // unix seconds of the last ReadMode::serve read
    // Filled by the caller: wall seconds the bounder took for this table.
    double compute_seconds = 0.0;

    friend bool operator==(const TableRecord&, const TableRecord&) = default;
};

// Returns a record for `table` with key, chain, light, receiver, res and params taken
// from its header (params = header.parameters) and the given mesh hashes, producer and
// compute time; the put_table-filled fields stay 0.
TableRecord make_table_record(const table::Table& table, std::vector<MeshHash> mesh_hashes,
                              std::string producer, double compute_seconds);

// A served table's last_access is rewritten at most this often (seconds), so that many
// fetches of one table do not each take the write lock.
inline constexpr std::int64_t k_touch_interval_seconds = 60;

// How a read treats the entry's bookkeeping.
enum class ReadMode {
    serve,    // a client fetch: updates last_access (when writable; see touch_table)
    inspect,  // ls/show/export/verify: changes nothing but corrupt-entry deletion
};

// The outcome of checking one stored table (verify_table).
enum class VerifyStatus {
    ok,                 // size, checksum, decoding and header all agree with the row
    missing,            // no table under the key
    size_mismatch,      // payload length differs from the row's payload_bytes
    checksum_mismatch,  // XXH3-64 of the payload differs from the row's checksum
    format_newer,       // payload or row format version newer than this program's
    undecodable,        // table_io deserialize failed (message says why)
    header_mismatch,    // decoded key/chain/light/receiver/res/entries differ from the row
};

struct VerifyResult {
    TableKey key{};
    VerifyStatus status = VerifyStatus::ok;
    std::string message;  // empty when ok, else what differs
};

// Returns "ok", "missing", "size_mismatch", ... for `status`.
std::string_view verify_status_name(VerifyStatus status);

// What evict_older_than removed (or, with dry_run, would remove).
struct EvictReport {
    std::vector<TableRecord> tables;
    std::vector<MeshRecord> meshes;  // meshes no remaining table or unfinished job uses
    std::uint64_t bytes = 0;         // payload + mesh bytes freed
};

enum class JobState : int { queued = 1, running = 2, complete = 3, failed = 4 };

// Returns "queued", "running", "complete" or "failed".
std::string_view job_state_name(JobState state);

// A precompute job row: the server's durable to-do list, so a server killed while
// computing requeues the job on its next start (recover_jobs).
struct JobRecord {
    TableKey key{};                     // the table this job produces
    JobState state = JobState::queued;
    std::vector<std::uint8_t> spec;     // opaque to the store: what the server needs to
                                        // rerun it (e.g. a serialized request message)
    std::vector<MeshHash> mesh_hashes;  // meshes it needs; never evicted while unfinished
    std::int64_t created_at = 0;        // unix seconds of enqueue
    std::int64_t started_at = 0;        // of the last start_job, 0 = never started
    std::int64_t finished_at = 0;       // of complete/fail, 0 = unfinished
    double progress = 0.0;              // in [0, 1], last set_job_progress
    std::uint32_t attempts = 0;         // number of start_job calls
    std::string error;                  // failed jobs: why

    friend bool operator==(const JobRecord&, const JobRecord&) = default;
};

struct EnqueueResult {
    JobRecord job;         // the row now stored
    bool created = false;  // false: an unfinished job for the key existed (coalesced)
};

// Totals over the whole store (for `caustics-cache stats`).
struct StoreSummary {
    std::uint64_t tables = 0;
    std::uint64_t table_entries = 0;
    std::uint64_t table_bytes = 0;  // sum of payload_bytes
    std::uint64_t meshes = 0;
    std::uint64_t mesh_bytes = 0;
    std::uint64_t jobs_unfinished = 0;  // queued or running
    std::uint64_t file_bytes = 0;       // the DB file (page_count * page_size)
    int schema_version = 0;
};

class Store {
  public:
    virtual ~Store() = default;

    // ---- meshes ----------------------------------------------------------------------
    // Stores canonical mesh bytes under `hash`. Returns true if stored now, false if the
    // mesh was already there (idempotent, counts mesh_duplicate). Fails invalid_argument
    // when the bytes break the canonical grammar or do not hash (XXH3-128) to `hash`.
    virtual Result<bool> put_mesh(const MeshHash& hash,
                                  std::span<const std::uint8_t> canonical_bytes) = 0;
    // Returns whether a mesh is stored under `hash` (no checksum check).
    virtual Result<bool> has_mesh(const MeshHash& hash) = 0;
    // Returns the subset of `hashes` that is not stored, in the given order.
    virtual Result<std::vector<MeshHash>> missing_meshes(std::span<const MeshHash> hashes) = 0;
    // Returns the canonical bytes (re-hashed and verified), or nullopt when absent or
    // corrupt (then counted and deleted).
    virtual Result<std::optional<std::vector<std::uint8_t>>> get_mesh(
        const MeshHash& hash) = 0;
    // Returns the record of `hash`, or nullopt when absent.
    virtual Result<std::optional<MeshRecord>> find_mesh(const MeshHash& hash) = 0;
    // Returns every mesh record, ordered by hash.
    virtual Result<std::vector<MeshRecord>> list_meshes() = 0;

    // ---- tables ----------------------------------------------------------------------
    // Stores (or replaces) the table `record.key` with its serialized payload and marks
    // a job with the same key complete, in ONE transaction. Fills the put_table fields of
    // the row (see TableRecord). Fails invalid_argument when the payload's magic, version,
    // key, chain, light, receiver or res disagrees with `record`, or when the payload is
    // larger than one stored value may be (SQLite: 1e9 bytes by default). The meshes need
    // not be stored. Counts table_stored.
    virtual Result<void> put_table(const TableRecord& record,
                                   std::span<const std::uint8_t> payload) = 0;
    // Returns the decoded table, or nullopt when absent, corrupt or of a future format
    // (corrupt/future: logged, counted, deleted). ReadMode::serve touches last_access.
    virtual Result<std::optional<table::Table>> get_table(const TableKey& key,
                                                          ReadMode mode) = 0;
    // Returns the payload bytes after the size and checksum checks (not decoded), or
    // nullopt as get_table. For passing a table on without decoding it.
    virtual Result<std::optional<std::vector<std::uint8_t>>> get_payload(
        const TableKey& key, ReadMode mode) = 0;
    // Returns the row of `key` without reading the payload, or nullopt when absent.
    virtual Result<std::optional<TableRecord>> find_table(const TableKey& key) = 0;
    // Returns the rows of every table (or of the tables using `mesh`), ordered by key.
    virtual Result<std::vector<TableRecord>> list_tables(
        std::optional<MeshHash> mesh) = 0;
    // Re-reads and checks the table (size, checksum, full decode, header vs row). Never
    // deletes or counts: the caller decides (e.g. evict_table). Fails only on I/O.
    virtual Result<VerifyResult> verify_table(const TableKey& key) = 0;
    // Records a use of the table `key` that read nothing from the store (a hit served
    // from a cache in memory): sets last_access to now, as a ReadMode::serve read does,
    // unless it is already within k_touch_interval_seconds of now (then nothing is
    // written, so frequent hits cost one small write a minute). Returns false when there
    // is no such table. Fails io_error when the store is read-only.
    virtual Result<bool> touch_table(const TableKey& key) = 0;
    // Removes the table `key`. Returns false if there was none. Counts table_evicted.
    virtual Result<bool> evict_table(const TableKey& key) = 0;
    // Removes tables whose last_access is older than now - age_seconds, then meshes
    // created before that cutoff that no table and no unfinished job references. With
    // dry_run nothing changes. Returns what was (would be) removed. Counts *_evicted.
    virtual Result<EvictReport> evict_older_than(std::int64_t age_seconds,
                                                 bool dry_run) = 0;

    // ---- jobs ------------------------------------------------------------------------
    // Creates a queued job (created_at = now, attempts 0) from `job.key`, `job.spec` and
    // `job.mesh_hashes`, unless an unfinished (queued/running) job has that key: then
    // returns it with created = false (identical requests coalesce). A complete or failed
    // row for the key is replaced. Counts job_queued or job_coalesced.
    virtual Result<EnqueueResult> enqueue_job(const JobRecord& job) = 0;
    // Marks the job running (started_at = now, attempts + 1, progress 0). Fails not_found
    // when there is no job, invalid_argument when it is not queued.
    virtual Result<void> start_job(const TableKey& key) = 0;
    // Records progress in [0, 1] (clamped). Fails not_found unless the job is running.
    // One write transaction per call: throttle (e.g. at most once a second).
    virtual Result<void> set_job_progress(const TableKey& key, double progress) = 0;
    // Marks the job failed with `error` (finished_at = now). Counts job_failed. Fails
    // not_found when there is no job.
    virtual Result<void> fail_job(const TableKey& key, std::string_view error) = 0;
    // Returns the job of `key`, or nullopt.
    virtual Result<std::optional<JobRecord>> find_job(const TableKey& key) = 0;
    // Returns every job, oldest first.
    virtual Result<std::vector<JobRecord>> list_jobs() = 0;
    // At server start: turns every running job (interrupted by a crash or shutdown) back
    // into queued (counts job_restarted each) and returns all queued jobs, oldest first.
    virtual Result<std::vector<JobRecord>> recover_jobs() = 0;
    // Removes the job row of `key`; returns false if there was none.
    virtual Result<bool> delete_job(const TableKey& key) = 0;

    // ---- statistics and maintenance -------------------------------------------------
    // Adds `delta` to the persistent counter `s` (one small transaction).
    virtual Result<void> add_stat(Statistic s, std::int64_t delta) = 0;
    // Returns every counter.
    virtual Result<StatCounters> read_stats() = 0;
    // Sets every counter to 0.
    virtual Result<void> zero_stats() = 0;
    // Returns the totals of the store.
    virtual Result<StoreSummary> summarize() = 0;
    // Returns "ok" or the problems a full integrity check of the file found.
    virtual Result<std::string> integrity_check() = 0;
    // Returns whether mutating calls are refused (opened read-only).
    virtual bool read_only() const = 0;
};

} // namespace caustics::store

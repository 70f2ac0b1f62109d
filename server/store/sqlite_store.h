// SPDX-License-Identifier: Apache-2.0
// SqliteStore: the Store (store.h) on one SQLite file. The only SQLite user of the
// project lives in server/store/; this header does not include sqlite3.h.
//
// File: WAL journal, synchronous=NORMAL (a committed transaction survives a process
// crash; a power loss may lose the last commits but never corrupts the file), foreign
// keys on, busy_timeout at open, schema version in PRAGMA user_version with forward-only
// migrations (migrations.h). The file must sit on local disk: WAL does not work on
// network file systems (DESIGN.md §7).
//
// Threads: a SqliteStore is safe to share. Writes go through one writer connection
// behind a mutex (one write transaction at a time, as SQLite allows anyway); reads use a
// pool of reader connections, so readers never wait for a writer (WAL snapshots).
// Several processes may open the same file (e.g. the server and `caustics-cache --db`);
// their writers wait for each other up to busy_timeout_ms.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>

#include "server/store/store.h"

namespace caustics::store {

struct OpenOptions {
    // Refuse every mutating call (io_error "read-only"); the file is opened with
    // SQLITE_OPEN_READONLY, never created, migrated or written, and no -wal/-shm file
    // is left behind: without a -wal file (no live writer) it is opened immutable=1, so a
    // file the user may only read works too. For offline inspection.
    bool read_only = false;
    // Create the file (and the schema) when it does not exist. Ignored when read_only.
    bool create = true;
    // How long a statement waits for another connection's lock before failing.
    int busy_timeout_ms = 10'000;
    // Reader connections kept open at most (more concurrent readers open extra ones
    // and close them after use).
    int max_idle_readers = 8;
    // Largest value (payload, mesh bytes) a write may store; 0 keeps SQLite's limit
    // (SQLITE_LIMIT_LENGTH, 1e9 bytes by default). Only lowers it.
    std::int64_t max_value_bytes = 0;
    // Unix seconds; the default reads the system clock. Tests inject fixed times.
    std::function<std::int64_t()> clock;
};

class SqliteStore final : public Store {
  public:
    // Opens (or creates) the store at `path` and migrates an older schema forward.
    // Fails: io_error when the file cannot be opened or is not a database;
    // invalid_argument when its schema version is newer than this program's
    // (k_schema_version, migrations.h) — the file is then left untouched; not_found
    // when it does not exist and create is false or read_only.
    static Result<std::unique_ptr<SqliteStore>> open(const std::filesystem::path& path,
                                                     const OpenOptions& options);
    ~SqliteStore() override;
    SqliteStore(const SqliteStore&) = delete;
    SqliteStore& operator=(const SqliteStore&) = delete;

    // Returns the path given to open.
    const std::filesystem::path& path() const;

    Result<bool> put_mesh(const MeshHash& hash,
                          std::span<const std::uint8_t> canonical_bytes) override;
    Result<bool> has_mesh(const MeshHash& hash) override;
    Result<std::vector<MeshHash>> missing_meshes(std::span<const MeshHash> hashes) override;
    Result<std::optional<std::vector<std::uint8_t>>> get_mesh(const MeshHash& hash) override;
    Result<std::optional<MeshRecord>> find_mesh(const MeshHash& hash) override;
    Result<std::vector<MeshRecord>> list_meshes() override;

    Result<void> put_table(const TableRecord& record,
                           std::span<const std::uint8_t> payload) override;
    Result<std::optional<table::Table>> get_table(const TableKey& key,
                                                  ReadMode mode) override;
    Result<std::optional<std::vector<std::uint8_t>>> get_payload(const TableKey& key,
                                                                 ReadMode mode) override;
    Result<std::optional<TableRecord>> find_table(const TableKey& key) override;
    Result<std::vector<TableRecord>> list_tables(std::optional<MeshHash> mesh) override;
    Result<VerifyResult> verify_table(const TableKey& key) override;
    Result<bool> touch_table(const TableKey& key) override;
    Result<bool> evict_table(const TableKey& key) override;
    Result<EvictReport> evict_older_than(std::int64_t age_seconds, bool dry_run) override;

    Result<EnqueueResult> enqueue_job(const JobRecord& job) override;
    Result<void> start_job(const TableKey& key) override;
    Result<void> set_job_progress(const TableKey& key, double progress) override;
    Result<void> fail_job(const TableKey& key, std::string_view error) override;
    Result<std::optional<JobRecord>> find_job(const TableKey& key) override;
    Result<std::vector<JobRecord>> list_jobs() override;
    Result<std::vector<JobRecord>> recover_jobs() override;
    Result<bool> delete_job(const TableKey& key) override;

    Result<void> add_stat(Statistic s, std::int64_t delta) override;
    Result<StatCounters> read_stats() override;
    Result<void> zero_stats() override;
    Result<StoreSummary> summarize() override;
    Result<std::string> integrity_check() override;
    bool read_only() const override;

    struct Impl;  // connections, pool, clock (sqlite_store_impl.h)

  private:
    explicit SqliteStore(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

} // namespace caustics::store

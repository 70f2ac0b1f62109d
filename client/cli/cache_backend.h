// SPDX-License-Identifier: Apache-2.0
// CacheBackend: what `caustics-cache` needs from a cache, behind one interface, so that
// the same commands run offline on a DB file (--db, DbCacheBackend) or against a live
// server (--server, over gRPC). Records are the CLI's own (cache_model.h), converted
// from the store's rows or from the service's reply messages.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/table/table.h"
#include "common/util/result.h"
#include "client/cli/cache_model.h"

namespace caustics::cli {

class CacheBackend {
  public:
    virtual ~CacheBackend() = default;

    // Returns e.g. "db /var/lib/caustics/cache.db" or "server 127.0.0.1:50051".
    virtual std::string describe() const = 0;
    // Returns every table row (with mesh hashes), ordered by key.
    virtual Result<std::vector<TableRow>> list_tables() = 0;
    // Returns every stored mesh, ordered by hash.
    virtual Result<std::vector<MeshRow>> list_meshes() = 0;
    // Returns the row of `key`, or nullopt when there is none.
    virtual Result<std::optional<TableRow>> find_table(const table::TableKey& key) = 0;
    // Returns the persistent counters and the store totals.
    virtual Result<CacheStats> stats() = 0;
    // Re-reads and checks one table (size, checksum, decode, header). Changes nothing;
    // status `missing` when there is no such table.
    virtual Result<VerifyRow> verify(const table::TableKey& key) = 0;
    // Returns the decoded table for export, or nullopt when absent or unusable. Does not
    // count as a client fetch (no hit counted, last_access unchanged).
    virtual Result<std::optional<table::Table>> fetch_table(const table::TableKey& key) = 0;
    // Removes the table `key` (with dry_run: only reports whether it exists). Returns
    // whether there was such a table.
    virtual Result<bool> evict(const table::TableKey& key, bool dry_run) = 0;
    // Removes tables not accessed for `age_seconds` and meshes nothing uses any more
    // (the store's evict_older_than). Returns what was (with dry_run: would be) removed.
    virtual Result<EvictReport> evict_older_than(std::int64_t age_seconds,
                                                        bool dry_run) = 0;
};

// Opens the DB file offline (server_api::open_offline_store). `writable` = false opens it
// read-only (nothing written or migrated; every command but a real evict); writable
// opens an existing file read-write. Fails as open_offline_store (not_found for a missing
// file).
Result<std::unique_ptr<CacheBackend>> open_db_backend(const std::filesystem::path& path,
                                                      bool writable);

// Connects to a live caustics-server at HOST:PORT (caustics.v1 through client/net:
// AdminClient and CacheClient on one channel). Fails io_error ("cannot connect to server
// ...") when it cannot connect within 5 s, at once when the connection is refused.
Result<std::unique_ptr<CacheBackend>> open_server_backend(const std::string& address);

} // namespace caustics::cli

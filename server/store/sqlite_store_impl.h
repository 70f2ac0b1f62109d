// SPDX-License-Identifier: Apache-2.0
// Internals of SqliteStore shared by its .cpp files: the writer connection and its mutex,
// the reader pool, the clock, and row <-> record helpers.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "server/store/sqlite_db.h"
#include "server/store/sqlite_store.h"

namespace caustics::store {

// A reader connection borrowed from the pool; returned to it on destruction.
class ReaderLease {
  public:
    ReaderLease(SqliteStore::Impl* impl, std::unique_ptr<sqlite::Connection> connection)
        : m_impl(impl), m_connection(std::move(connection)) {}
    ReaderLease(ReaderLease&&) noexcept = default;
    ReaderLease& operator=(ReaderLease&&) = delete;
    ~ReaderLease();
    sqlite::Connection& operator*() const { return *m_connection; }

  private:
    SqliteStore::Impl* m_impl;
    std::unique_ptr<sqlite::Connection> m_connection;
};

struct SqliteStore::Impl {
    std::filesystem::path path;
    OpenOptions options;
    std::mutex writer_mutex;
    std::unique_ptr<sqlite::Connection> writer;  // null when read-only
    bool immutable = false;  // read-only on a file with no -wal: immutable=1 readers
    std::mutex pool_mutex;
    std::vector<std::unique_ptr<sqlite::Connection>> idle_readers;

    // Returns the clock's unix seconds.
    std::int64_t now() const;
    // Returns a pooled (or new) read-only connection. Fails io_error.
    Result<ReaderLease> reader();
    // Returns io_error "<path>: store is open read-only (cannot <what>)".
    Error read_only_error(std::string_view what) const;

    // Runs body(connection) inside one write transaction on the writer connection (under
    // the writer mutex); commits when body succeeds, rolls back when it fails.
    template <typename F> auto write(std::string_view what, F&& body)
        -> decltype(body(std::declval<sqlite::Connection&>())) {
        if (!writer)
            return tl::unexpected(read_only_error(what));
        std::lock_guard<std::mutex> lock(writer_mutex);
        auto txn = sqlite::Transaction::begin(*writer, sqlite::Transaction::Kind::write);
        if (!txn)
            return tl::unexpected(txn.error());
        auto result = body(*writer);
        if (!result)
            return result;
        auto committed = txn->commit();
        if (!committed)
            return tl::unexpected(committed.error());
        return result;
    }

    // Runs body(connection) inside one read transaction (one WAL snapshot) on a pooled
    // reader connection.
    template <typename F> auto read(F&& body)
        -> decltype(body(std::declval<sqlite::Connection&>())) {
        auto lease = reader();
        if (!lease)
            return tl::unexpected(lease.error());
        auto txn = sqlite::Transaction::begin(**lease, sqlite::Transaction::Kind::read);
        if (!txn)
            return tl::unexpected(txn.error());
        auto result = body(**lease);
        if (!result)
            return result;
        auto committed = txn->commit();
        if (!committed)
            return tl::unexpected(committed.error());
        return result;
    }
};

// Column list of a TableRecord row, in the order read_table_row expects.
inline constexpr const char* k_table_columns =
    "key, chain, light, receiver, res, params, producer, format_version, entries, "
    "payload_bytes, checksum, compute_seconds, created_at, last_access";

// Returns the row at the statement's current position (columns as k_table_columns,
// starting at `first`), without mesh hashes.
TableRecord read_table_row(const sqlite::Statement& stmt, int first = 0);

// Returns the mesh hashes that `sql` (one `mesh_hash` column, one `?` for the key, ordered
// by position) selects for `key`.
Result<std::vector<MeshHash>> read_mesh_links(sqlite::Connection& db, const char* sql,
                                              const TableKey& key);

// Returns the mesh hashes of the table `key`, in position order.
Result<std::vector<MeshHash>> read_table_meshes(sqlite::Connection& db, const TableKey& key);

// Returns the row of `key` with its mesh hashes, or nullopt.
Result<std::optional<TableRecord>> load_table_row(sqlite::Connection& db, const TableKey& key);

// Adds `delta` to counter `s` inside the caller's write transaction.
Result<void> add_stat_in(sqlite::Connection& db, Statistic s, std::int64_t delta);

// Removes the table `key` (its payload and mesh links cascade) and any finished job row
// of that key, inside the caller's write transaction. Returns whether a table was removed.
Result<bool> delete_table_in(sqlite::Connection& db, const TableKey& key);

// Removes the job row of `key` (its mesh links cascade) inside the caller's write
// transaction.
Result<void> delete_job_in(sqlite::Connection& db, const TableKey& key);

} // namespace caustics::store

// SPDX-License-Identifier: Apache-2.0
// SqliteStore: opening, the connection pool, meshes, statistics and maintenance. Tables
// are in sqlite_tables.cpp, jobs in sqlite_jobs.cpp.
#include "server/store/sqlite_store.h"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "common/util/log.h"
#include "server/store/migrations.h"
#include "server/store/sqlite_store_impl.h"

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace caustics::store {
namespace {

MeshHash hash_bytes(std::span<const std::uint8_t> bytes) {
    const XXH128_hash_t h = XXH3_128bits(bytes.data(), bytes.size());
    XXH128_canonical_t canonical;
    XXH128_canonicalFromHash(&canonical, h);
    MeshHash out;
    std::memcpy(out.bytes.data(), canonical.digest, out.bytes.size());
    return out;
}

MeshRecord read_mesh_row(const sqlite::Statement& stmt) {
    MeshRecord r;
    r.hash.bytes = stmt.column_hash(0);
    r.triangles = static_cast<std::uint64_t>(stmt.column_int(1));
    r.bytes = static_cast<std::uint64_t>(stmt.column_int(2));
    r.created_at = stmt.column_int(3);
    return r;
}

// Opens the writer: checks the version before anything writes, then WAL and migrations.
Result<std::unique_ptr<sqlite::Connection>> open_writer(const std::filesystem::path& path,
                                                        const OpenOptions& options) {
    CAUSTICS_TRY_ASSIGN(auto db, sqlite::Connection::open(path, false, options.create,
                                                          options.busy_timeout_ms));
    CAUSTICS_TRY(check_schema_version(*db));
    {
        // Scoped: a statement left mid-step would block the migration's COMMIT.
        CAUSTICS_TRY_ASSIGN(auto stmt, db->prepare("PRAGMA journal_mode = WAL"));
        CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
        if (!row || stmt.column_text(0) != "wal")
            return fail(ErrorCode::io_error,
                        path.string() + ": cannot switch to WAL journal mode (got '" +
                            (row ? stmt.column_text(0) : std::string()) +
                            "'); is the file on a network file system?");
    }
    CAUSTICS_TRY(db->exec("PRAGMA synchronous = NORMAL"));
    if (options.max_value_bytes > 0 && options.max_value_bytes < db->max_blob_bytes())
        sqlite3_limit(db->handle(), SQLITE_LIMIT_LENGTH,
                      static_cast<int>(std::min<std::int64_t>(options.max_value_bytes,
                                                              db->max_blob_bytes())));
    CAUSTICS_TRY(migrate(*db));
    return db;
}

}  // namespace

ReaderLease::~ReaderLease() {
    if (!m_connection)
        return;
    std::lock_guard<std::mutex> lock(m_impl->pool_mutex);
    if (static_cast<int>(m_impl->idle_readers.size()) < m_impl->options.max_idle_readers)
        m_impl->idle_readers.push_back(std::move(m_connection));
}

std::int64_t SqliteStore::Impl::now() const {
    if (options.clock)
        return options.clock();
    return std::chrono::duration_cast<std::chrono::seconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

Result<ReaderLease> SqliteStore::Impl::reader() {
    {
        std::lock_guard<std::mutex> lock(pool_mutex);
        if (!idle_readers.empty()) {
            auto connection = std::move(idle_readers.back());
            idle_readers.pop_back();
            return ReaderLease(this, std::move(connection));
        }
    }
    CAUSTICS_TRY_ASSIGN(auto connection, sqlite::Connection::open(path, true, false,
                                                                  options.busy_timeout_ms,
                                                                  immutable));
    return ReaderLease(this, std::move(connection));
}

Error SqliteStore::Impl::read_only_error(std::string_view what) const {
    return Error{ErrorCode::io_error, path.string() + ": store is open read-only (cannot " +
                                          std::string(what) + ")"};
}

Result<std::unique_ptr<SqliteStore>> SqliteStore::open(const std::filesystem::path& path,
                                                       const OpenOptions& options) {
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->options = options;
    if (impl->options.max_idle_readers < 0)
        impl->options.max_idle_readers = 0;
    if (!options.read_only) {
        CAUSTICS_TRY_ASSIGN(impl->writer, open_writer(path, options));
    } else {
        // No -wal file: every commit is in the main file and no process has it open for
        // writing, so it is read as immutable — no -shm/-wal are created, and a file the
        // user may read but not write (the server's, in its folder) opens (issue 14.9).
        // With a -wal (a live server, or a crash) the normal read-only open reads it.
        std::error_code ec;
        impl->immutable = !std::filesystem::exists(path.string() + "-wal", ec);
        CAUSTICS_TRY_ASSIGN(auto db, sqlite::Connection::open(path, true, false,
                                                              options.busy_timeout_ms,
                                                              impl->immutable));
        CAUSTICS_TRY_ASSIGN(const int version, check_schema_version(*db));
        if (version != k_schema_version)
            return fail(ErrorCode::invalid_argument,
                        path.string() + ": store schema version " + std::to_string(version) +
                            (version == 0 ? " (empty file)" : "") +
                            " needs a migration to " + std::to_string(k_schema_version) +
                            "; open it once writable (e.g. start the server)");
        impl->idle_readers.push_back(std::move(db));
    }
    return std::unique_ptr<SqliteStore>(new SqliteStore(std::move(impl)));
}

SqliteStore::SqliteStore(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
SqliteStore::~SqliteStore() = default;

const std::filesystem::path& SqliteStore::path() const { return m_impl->path; }
bool SqliteStore::read_only() const { return !m_impl->writer; }

Result<bool> SqliteStore::put_mesh(const MeshHash& hash,
                                   std::span<const std::uint8_t> canonical_bytes) {
    CAUSTICS_TRY_ASSIGN(const std::uint64_t triangles,
                        canonical_mesh_triangles(canonical_bytes));
    if (hash_bytes(canonical_bytes) != hash)
        return fail(ErrorCode::invalid_argument,
                    "mesh bytes do not hash to " + hash.to_hex() + " (XXH3-128)");
    const std::int64_t now = m_impl->now();
    return m_impl->write("store a mesh", [&](sqlite::Connection& db) -> Result<bool> {
        {
            CAUSTICS_TRY_ASSIGN(auto exists, db.prepare("SELECT 1 FROM meshes WHERE hash = ?"));
            exists.bind_blob(1, hash.bytes);
            CAUSTICS_TRY_ASSIGN(const bool found, exists.step());
            if (found) {
                CAUSTICS_TRY(add_stat_in(db, Statistic::mesh_duplicate, 1));
                return false;
            }
        }
        CAUSTICS_TRY_ASSIGN(auto insert, db.prepare("INSERT INTO meshes(hash, triangles, "
                                                    "size, created_at) VALUES(?, ?, ?, ?)"));
        insert.bind_blob(1, hash.bytes)
            .bind(2, static_cast<std::int64_t>(triangles))
            .bind(3, static_cast<std::int64_t>(canonical_bytes.size()))
            .bind(4, now);
        CAUSTICS_TRY(insert.run());
        CAUSTICS_TRY_ASSIGN(auto data,
                            db.prepare("INSERT INTO mesh_data(hash, data) VALUES(?, ?)"));
        data.bind_blob(1, hash.bytes).bind_blob(2, canonical_bytes);
        CAUSTICS_TRY(data.run());
        CAUSTICS_TRY(add_stat_in(db, Statistic::mesh_stored, 1));
        return true;
    });
}

Result<bool> SqliteStore::has_mesh(const MeshHash& hash) {
    CAUSTICS_TRY_ASSIGN(auto missing, missing_meshes(std::span<const MeshHash>(&hash, 1)));
    return missing.empty();
}

Result<std::vector<MeshHash>> SqliteStore::missing_meshes(std::span<const MeshHash> hashes) {
    return m_impl->read([&](sqlite::Connection& db) -> Result<std::vector<MeshHash>> {
        std::vector<MeshHash> missing;
        for (const MeshHash& hash : hashes) {
            CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("SELECT 1 FROM meshes WHERE hash = ?"));
            stmt.bind_blob(1, hash.bytes);
            CAUSTICS_TRY_ASSIGN(const bool found, stmt.step());
            if (!found)
                missing.push_back(hash);
        }
        return missing;
    });
}

Result<std::optional<std::vector<std::uint8_t>>> SqliteStore::get_mesh(const MeshHash& hash) {
    using Bytes = std::optional<std::vector<std::uint8_t>>;
    constexpr const char* k_select = "SELECT data FROM mesh_data WHERE hash = ?";
    CAUSTICS_TRY_ASSIGN(Bytes bytes, m_impl->read([&](sqlite::Connection& db) -> Result<Bytes> {
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare(k_select));
        stmt.bind_blob(1, hash.bytes);
        CAUSTICS_TRY_ASSIGN(const bool found, stmt.step());
        if (!found)
            return Bytes();
        const auto blob = stmt.column_blob(0);
        return Bytes(std::vector<std::uint8_t>(blob.begin(), blob.end()));
    }));
    if (!bytes || hash_bytes(*bytes) == hash)
        return bytes;
    log::warn("store: mesh " + hash.to_hex() + " is corrupt (bytes do not hash to it)" +
              (read_only() ? "" : "; deleted"));
    if (read_only())
        return Bytes();
    auto dropped = m_impl->write("delete a corrupt mesh", [&](sqlite::Connection& db) -> Result<void> {
        // Re-check under the write lock: a concurrent put_mesh may have replaced it.
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare(k_select));
        stmt.bind_blob(1, hash.bytes);
        CAUSTICS_TRY_ASSIGN(const bool found, stmt.step());
        if (!found || hash_bytes(stmt.column_blob(0)) == hash)
            return {};
        CAUSTICS_TRY_ASSIGN(auto del, db.prepare("DELETE FROM meshes WHERE hash = ?"));
        del.bind_blob(1, hash.bytes);
        CAUSTICS_TRY(del.run());
        return add_stat_in(db, Statistic::store_corrupt_entry, 1);
    });
    if (!dropped)
        return tl::unexpected(dropped.error());
    return Bytes();
}

Result<std::optional<MeshRecord>> SqliteStore::find_mesh(const MeshHash& hash) {
    return m_impl->read([&](sqlite::Connection& db) -> Result<std::optional<MeshRecord>> {
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("SELECT hash, triangles, size, created_at "
                                                  "FROM meshes WHERE hash = ?"));
        stmt.bind_blob(1, hash.bytes);
        CAUSTICS_TRY_ASSIGN(const bool found, stmt.step());
        if (!found)
            return std::optional<MeshRecord>();
        return std::optional<MeshRecord>(read_mesh_row(stmt));
    });
}

Result<std::vector<MeshRecord>> SqliteStore::list_meshes() {
    return m_impl->read([&](sqlite::Connection& db) -> Result<std::vector<MeshRecord>> {
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("SELECT hash, triangles, size, created_at "
                                                  "FROM meshes ORDER BY hash"));
        std::vector<MeshRecord> out;
        for (;;) {
            CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
            if (!row)
                return out;
            out.push_back(read_mesh_row(stmt));
        }
    });
}

} // namespace caustics::store

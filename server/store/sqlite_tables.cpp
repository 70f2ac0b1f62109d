// SPDX-License-Identifier: Apache-2.0
// SqliteStore: tables (rows, put, listing, eviction); checked reads are in
// sqlite_table_reads.cpp.
#include <algorithm>
#include <map>
#include <string>

#include "server/store/payload_check.h"
#include "server/store/sqlite_store_impl.h"

namespace caustics::store {
namespace {

Result<TableRecord> insert_row(sqlite::Connection& db, const TableRecord& r,
                               std::span<const std::uint8_t> payload) {
    CAUSTICS_TRY_ASSIGN(auto insert,
                        db.prepare("INSERT INTO tables(key, chain, light, receiver, res, "
                                   "params, producer, format_version, entries, payload_bytes, "
                                   "checksum, compute_seconds, created_at, last_access) "
                                   "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
    insert.bind_blob(1, r.key)
        .bind(2, static_cast<std::int64_t>(r.chain))
        .bind(3, static_cast<std::int64_t>(r.light))
        .bind(4, static_cast<std::int64_t>(r.receiver))
        .bind(5, static_cast<std::int64_t>(r.res))
        .bind_text(6, r.params)
        .bind_text(7, r.producer)
        .bind(8, static_cast<std::int64_t>(r.format_version))
        .bind(9, static_cast<std::int64_t>(r.entries))
        .bind(10, static_cast<std::int64_t>(r.payload_bytes))
        .bind(11, static_cast<std::int64_t>(r.checksum))
        .bind(12, r.compute_seconds)
        .bind(13, r.created_at)
        .bind(14, r.last_access);
    CAUSTICS_TRY(insert.run());
    CAUSTICS_TRY_ASSIGN(auto data, db.prepare("INSERT INTO payloads(key, data) VALUES(?, ?)"));
    data.bind_blob(1, r.key).bind_blob(2, payload);
    CAUSTICS_TRY(data.run());
    for (std::size_t k = 0; k < r.mesh_hashes.size(); ++k) {
        CAUSTICS_TRY_ASSIGN(auto link, db.prepare("INSERT INTO table_meshes(table_key, "
                                                  "position, mesh_hash) VALUES(?, ?, ?)"));
        link.bind_blob(1, r.key)
            .bind(2, static_cast<std::int64_t>(k))
            .bind_blob(3, r.mesh_hashes[k].bytes);
        CAUSTICS_TRY(link.run());
    }
    return r;
}

}  // namespace

TableRecord read_table_row(const sqlite::Statement& stmt, int first) {
    TableRecord r;
    auto u32 = [&](int c) { return static_cast<std::uint32_t>(stmt.column_int(first + c)); };
    auto u64 = [&](int c) { return static_cast<std::uint64_t>(stmt.column_int(first + c)); };
    r.key = stmt.column_hash(first);
    r.chain = static_cast<scene::Chain>(stmt.column_int(first + 1));
    r.light = u32(2);
    r.receiver = u32(3);
    r.res = u32(4);
    r.params = stmt.column_text(first + 5);
    r.producer = stmt.column_text(first + 6);
    r.format_version = u32(7);
    r.entries = u64(8);
    r.payload_bytes = u64(9);
    r.checksum = u64(10);
    r.compute_seconds = stmt.column_double(first + 11);
    r.created_at = stmt.column_int(first + 12);
    r.last_access = stmt.column_int(first + 13);
    return r;
}

Result<std::vector<MeshHash>> read_mesh_links(sqlite::Connection& db, const char* sql,
                                              const TableKey& key) {
    CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare(sql));
    stmt.bind_blob(1, key);
    std::vector<MeshHash> out;
    for (;;) {
        CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
        if (!row)
            return out;
        out.push_back(MeshHash{stmt.column_hash(0)});
    }
}

Result<std::vector<MeshHash>> read_table_meshes(sqlite::Connection& db, const TableKey& key) {
    return read_mesh_links(
        db, "SELECT mesh_hash FROM table_meshes WHERE table_key = ? ORDER BY position", key);
}

Result<std::optional<TableRecord>> load_table_row(sqlite::Connection& db, const TableKey& key) {
    std::optional<TableRecord> out;
    {
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("SELECT key, chain, light, receiver, res, "
                                                  "params, producer, format_version, entries, "
                                                  "payload_bytes, checksum, compute_seconds, "
                                                  "created_at, last_access FROM tables "
                                                  "WHERE key = ?"));
        stmt.bind_blob(1, key);
        CAUSTICS_TRY_ASSIGN(const bool found, stmt.step());
        if (!found)
            return out;
        out = read_table_row(stmt);
    }
    CAUSTICS_TRY_ASSIGN(out->mesh_hashes, read_table_meshes(db, key));
    return out;
}

Result<bool> delete_table_in(sqlite::Connection& db, const TableKey& key) {
    CAUSTICS_TRY_ASSIGN(auto del, db.prepare("DELETE FROM tables WHERE key = ?"));
    del.bind_blob(1, key);
    CAUSTICS_TRY(del.run());
    const bool removed = db.changes() > 0;
    CAUSTICS_TRY_ASSIGN(auto jobs, db.prepare("DELETE FROM jobs WHERE key = ? AND state IN "
                                              "(3, 4)"));
    jobs.bind_blob(1, key);
    CAUSTICS_TRY(jobs.run());
    return removed;
}

Result<void> SqliteStore::put_table(const TableRecord& record,
                                    std::span<const std::uint8_t> payload) {
    CAUSTICS_TRY_ASSIGN(const PayloadHeader header, read_payload_header(payload));
    std::string diff;
    if (header.format_version != table::k_table_format_version)
        diff = "format version " + std::to_string(header.format_version) + " (this program "
               "writes " + std::to_string(table::k_table_format_version) + ")";
    else if (header.key != record.key)
        diff = "key " + key_to_hex(header.key);
    else if (header.chain != static_cast<std::uint32_t>(record.chain))
        diff = "chain " + std::to_string(header.chain);
    else if (header.light != record.light || header.receiver != record.receiver)
        diff = "light/receiver " + std::to_string(header.light) + "/" +
               std::to_string(header.receiver);
    else if (header.res != record.res)
        diff = "res " + std::to_string(header.res);
    if (!diff.empty())
        return fail(ErrorCode::invalid_argument, "put_table " + key_to_hex(record.key) +
                                                     ": the payload has " + diff +
                                                     ", which disagrees with the record");
    TableRecord row = record;
    row.format_version = header.format_version;
    row.entries = header.entries;
    row.payload_bytes = payload.size();
    row.checksum = payload_checksum(payload);
    row.created_at = row.last_access = m_impl->now();
    return m_impl->write("store a table", [&](sqlite::Connection& db) -> Result<void> {
        if (static_cast<std::int64_t>(payload.size()) > db.max_blob_bytes())
            return fail(ErrorCode::invalid_argument,
                        "put_table " + key_to_hex(record.key) + ": the payload has " +
                            std::to_string(payload.size()) + " bytes, more than the " +
                            std::to_string(db.max_blob_bytes()) +
                            " bytes SQLite stores in one value");
        CAUSTICS_TRY_ASSIGN(auto del, db.prepare("DELETE FROM tables WHERE key = ?"));
        del.bind_blob(1, row.key);
        CAUSTICS_TRY(del.run());
        CAUSTICS_TRY(insert_row(db, row, payload));
        CAUSTICS_TRY_ASSIGN(auto job, db.prepare("UPDATE jobs SET state = 3, progress = 1, "
                                                 "finished_at = ?, error = '' WHERE key = ?"));
        job.bind(1, row.created_at).bind_blob(2, row.key);
        CAUSTICS_TRY(job.run());
        return add_stat_in(db, Statistic::table_stored, 1);
    });
}

Result<std::optional<TableRecord>> SqliteStore::find_table(const TableKey& key) {
    return m_impl->read([&](sqlite::Connection& db) { return load_table_row(db, key); });
}

Result<std::vector<TableRecord>> SqliteStore::list_tables(std::optional<MeshHash> mesh) {
    return m_impl->read([&](sqlite::Connection& db) -> Result<std::vector<TableRecord>> {
        std::map<TableKey, std::vector<MeshHash>> links;
        {
            CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("SELECT table_key, mesh_hash FROM "
                                                      "table_meshes ORDER BY table_key, "
                                                      "position"));
            for (;;) {
                CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
                if (!row)
                    break;
                links[stmt.column_hash(0)].push_back(MeshHash{stmt.column_hash(1)});
            }
        }
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("SELECT key, chain, light, receiver, res, "
                                                  "params, producer, format_version, entries, "
                                                  "payload_bytes, checksum, compute_seconds, "
                                                  "created_at, last_access FROM tables "
                                                  "ORDER BY key"));
        std::vector<TableRecord> out;
        for (;;) {
            CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
            if (!row)
                return out;
            TableRecord record = read_table_row(stmt);
            if (auto it = links.find(record.key); it != links.end())
                record.mesh_hashes = it->second;
            if (mesh && std::find(record.mesh_hashes.begin(), record.mesh_hashes.end(),
                                  *mesh) == record.mesh_hashes.end())
                continue;
            out.push_back(std::move(record));
        }
    });
}

Result<bool> SqliteStore::evict_table(const TableKey& key) {
    return m_impl->write("evict a table", [&](sqlite::Connection& db) -> Result<bool> {
        CAUSTICS_TRY_ASSIGN(const bool removed, delete_table_in(db, key));
        if (removed)
            CAUSTICS_TRY(add_stat_in(db, Statistic::table_evicted, 1));
        return removed;
    });
}

Result<EvictReport> SqliteStore::evict_older_than(std::int64_t age_seconds, bool dry_run) {
    if (age_seconds < 0)
        return fail(ErrorCode::invalid_argument, "evict: negative age");
    const std::int64_t cutoff = m_impl->now() - age_seconds;
    auto body = [&](sqlite::Connection& db) -> Result<EvictReport> {
        EvictReport report;
        {
            CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("SELECT key FROM tables WHERE "
                                                      "last_access < ? ORDER BY key"));
            stmt.bind(1, cutoff);
            std::vector<TableKey> keys;
            for (;;) {
                CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
                if (!row)
                    break;
                keys.push_back(stmt.column_hash(0));
            }
            for (const TableKey& key : keys) {
                CAUSTICS_TRY_ASSIGN(auto record, load_table_row(db, key));
                if (record) {
                    report.bytes += record->payload_bytes;
                    report.tables.push_back(std::move(*record));
                }
            }
        }
        {
            // Meshes older than the cutoff that no surviving table and no unfinished job
            // uses (the evicted tables are exactly those with last_access < cutoff).
            CAUSTICS_TRY_ASSIGN(
                auto stmt,
                db.prepare("SELECT m.hash, m.triangles, m.size, m.created_at FROM meshes m "
                           "WHERE m.created_at < ?1 AND NOT EXISTS (SELECT 1 FROM "
                           "table_meshes tm JOIN tables t ON t.key = tm.table_key WHERE "
                           "tm.mesh_hash = m.hash AND t.last_access >= ?1) AND NOT EXISTS "
                           "(SELECT 1 FROM job_meshes jm JOIN jobs j ON j.key = jm.job_key "
                           "WHERE jm.mesh_hash = m.hash AND j.state IN (1, 2)) ORDER BY "
                           "m.hash"));
            stmt.bind(1, cutoff);
            for (;;) {
                CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
                if (!row)
                    break;
                MeshRecord mesh;
                mesh.hash.bytes = stmt.column_hash(0);
                mesh.triangles = static_cast<std::uint64_t>(stmt.column_int(1));
                mesh.bytes = static_cast<std::uint64_t>(stmt.column_int(2));
                mesh.created_at = stmt.column_int(3);
                report.bytes += mesh.bytes;
                report.meshes.push_back(mesh);
            }
        }
        if (dry_run)
            return report;
        for (const TableRecord& t : report.tables)
            CAUSTICS_TRY(delete_table_in(db, t.key));
        for (const MeshRecord& m : report.meshes) {
            CAUSTICS_TRY_ASSIGN(auto del, db.prepare("DELETE FROM meshes WHERE hash = ?"));
            del.bind_blob(1, m.hash.bytes);
            CAUSTICS_TRY(del.run());
        }
        CAUSTICS_TRY(add_stat_in(db, Statistic::table_evicted,
                                 static_cast<std::int64_t>(report.tables.size())));
        CAUSTICS_TRY(add_stat_in(db, Statistic::mesh_evicted,
                                 static_cast<std::int64_t>(report.meshes.size())));
        return report;
    };
    if (dry_run)
        return m_impl->read(body);
    return m_impl->write("evict", body);
}

} // namespace caustics::store

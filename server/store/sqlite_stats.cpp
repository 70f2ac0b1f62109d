// SPDX-License-Identifier: Apache-2.0
// SqliteStore: statistics counters, totals and the integrity check.
#include "server/store/migrations.h"
#include "server/store/sqlite_store_impl.h"

namespace caustics::store {

Result<void> add_stat_in(sqlite::Connection& db, Statistic s, std::int64_t delta) {
    if (delta == 0)
        return {};
    CAUSTICS_TRY_ASSIGN(auto stmt,
                        db.prepare("INSERT INTO stats(id, value) VALUES(?, ?) ON CONFLICT(id) "
                                   "DO UPDATE SET value = value + excluded.value"));
    stmt.bind(1, static_cast<std::int64_t>(s)).bind(2, delta);
    return stmt.run();
}

Result<void> SqliteStore::add_stat(Statistic s, std::int64_t delta) {
    return m_impl->write("count a statistic", [&](sqlite::Connection& db) {
        return add_stat_in(db, s, delta);
    });
}

Result<StatCounters> SqliteStore::read_stats() {
    return m_impl->read([&](sqlite::Connection& db) -> Result<StatCounters> {
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("SELECT id, value FROM stats"));
        StatCounters counters;
        for (;;) {
            CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
            if (!row)
                return counters;
            const std::int64_t id = stmt.column_int(0);
            // Ids of a newer program are kept in the file but not shown.
            if (id >= 1 && id <= k_max_statistic_id)
                counters.set(static_cast<Statistic>(id), stmt.column_int(1));
        }
    });
}

Result<void> SqliteStore::zero_stats() {
    return m_impl->write("zero the statistics", [&](sqlite::Connection& db) {
        return db.exec("DELETE FROM stats");
    });
}

Result<StoreSummary> SqliteStore::summarize() {
    return m_impl->read([&](sqlite::Connection& db) -> Result<StoreSummary> {
        StoreSummary s;
        auto scalars = [&](const char* sql, std::initializer_list<std::uint64_t*> out)
            -> Result<void> {
            CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare(sql));
            CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
            int column = 0;
            for (std::uint64_t* value : out)
                *value = row ? static_cast<std::uint64_t>(stmt.column_int(column++)) : 0;
            return {};
        };
        CAUSTICS_TRY(scalars("SELECT count(*), total(entries), total(payload_bytes) FROM tables",
                             {&s.tables, &s.table_entries, &s.table_bytes}));
        CAUSTICS_TRY(scalars("SELECT count(*), total(size) FROM meshes",
                             {&s.meshes, &s.mesh_bytes}));
        CAUSTICS_TRY(scalars("SELECT count(*) FROM jobs WHERE state IN (1, 2)",
                             {&s.jobs_unfinished}));
        std::uint64_t pages = 0, page_size = 0;
        CAUSTICS_TRY(scalars("PRAGMA page_count", {&pages}));
        CAUSTICS_TRY(scalars("PRAGMA page_size", {&page_size}));
        s.file_bytes = pages * page_size;
        CAUSTICS_TRY_ASSIGN(s.schema_version, read_schema_version(db));
        return s;
    });
}

Result<std::string> SqliteStore::integrity_check() {
    return m_impl->read([&](sqlite::Connection& db) -> Result<std::string> {
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("PRAGMA integrity_check"));
        std::string out;
        for (;;) {
            CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
            if (!row)
                break;
            if (!out.empty())
                out += '\n';
            out += stmt.column_text(0);
        }
        CAUSTICS_TRY_ASSIGN(auto fk, db.prepare("PRAGMA foreign_key_check"));
        CAUSTICS_TRY_ASSIGN(const bool violation, fk.step());
        if (violation) {
            if (out == "ok")
                out.clear();
            else
                out += '\n';
            out += "foreign key violation in table " + fk.column_text(0);
        }
        return out;
    });
}

} // namespace caustics::store

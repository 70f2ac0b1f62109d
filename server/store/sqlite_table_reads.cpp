// SPDX-License-Identifier: Apache-2.0
// SqliteStore: checked table reads and last_access bookkeeping (touch_table). A row whose
// payload fails its checks reads as a miss, is logged, counted (store_corrupt_entry) and
// deleted (ccache: a bad entry is a miss).
#include <string>

#include "common/util/log.h"
#include "server/store/payload_check.h"
#include "server/store/sqlite_store_impl.h"

namespace caustics::store {
namespace {

struct Checked {
    TableRecord row;
    VerifyResult verdict;
    std::optional<std::vector<std::uint8_t>> bytes;  // when keep_bytes and ok
    std::optional<table::Table> table;               // when decode and ok
};

// Reads the row and payload of `key` and checks them (decode: fully). Returns nullopt
// when there is no row.
Result<std::optional<Checked>> read_checked(sqlite::Connection& db, const TableKey& key,
                                            bool decode, bool keep_bytes) {
    CAUSTICS_TRY_ASSIGN(auto row, load_table_row(db, key));
    if (!row)
        return std::optional<Checked>();
    Checked out;
    out.row = std::move(*row);
    CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("SELECT data FROM payloads WHERE key = ?"));
    stmt.bind_blob(1, key);
    CAUSTICS_TRY_ASSIGN(const bool found, stmt.step());
    if (!found) {
        out.verdict = VerifyResult{key, VerifyStatus::size_mismatch, "payload row missing"};
        return std::optional<Checked>(std::move(out));
    }
    const auto blob = stmt.column_blob(0);
    out.verdict = decode ? check_payload(out.row, blob, &out.table)
                         : check_payload_integrity(out.row, blob);
    if (keep_bytes && out.verdict.status == VerifyStatus::ok)
        out.bytes.emplace(blob.begin(), blob.end());
    return std::optional<Checked>(std::move(out));
}

// Logs the bad entry and, when writable, deletes it after re-checking under the write
// lock (a concurrent put_table may have replaced it with a good one).
Result<void> drop_corrupt(SqliteStore::Impl& impl, const TableKey& key, bool decode,
                          const VerifyResult& verdict) {
    const bool writable = impl.writer != nullptr;
    log::warn("store: table " + key_to_hex(key) + " is unusable (" +
              std::string(verify_status_name(verdict.status)) + ": " + verdict.message +
              ")" + (writable ? "; deleted, it reads as a miss" : "; reads as a miss"));
    if (!writable)
        return {};
    return impl.write("delete a corrupt table", [&](sqlite::Connection& db) -> Result<void> {
        CAUSTICS_TRY_ASSIGN(auto again, read_checked(db, key, decode, false));
        if (!again || again->verdict.status == VerifyStatus::ok)
            return {};
        CAUSTICS_TRY(delete_table_in(db, key));
        return add_stat_in(db, Statistic::store_corrupt_entry, 1);
    });
}

// Sets last_access of `key` to `now` (one write transaction). Returns whether a row was
// there.
Result<bool> write_last_access(SqliteStore::Impl& impl, const TableKey& key,
                               std::int64_t now) {
    return impl.write("touch a table", [&](sqlite::Connection& db) -> Result<bool> {
        CAUSTICS_TRY_ASSIGN(auto stmt,
                            db.prepare("UPDATE tables SET last_access = ? WHERE key = ?"));
        stmt.bind(1, now).bind_blob(2, key);
        CAUSTICS_TRY(stmt.run());
        return db.changes() > 0;
    });
}

// Returns the last_access of `key`, or nullopt when there is no such table.
Result<std::optional<std::int64_t>> read_last_access(sqlite::Connection& db,
                                                     const TableKey& key) {
    CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("SELECT last_access FROM tables WHERE key = ?"));
    stmt.bind_blob(1, key);
    CAUSTICS_TRY_ASSIGN(const bool found, stmt.step());
    if (!found)
        return std::optional<std::int64_t>();
    return std::optional<std::int64_t>(stmt.column_int(0));
}

// True when a last_access of `last_access` is due for rewriting at `now`.
bool touch_due(std::int64_t last_access, std::int64_t now) {
    return last_access < now - k_touch_interval_seconds;
}

// The common read path of get_table and get_payload.
Result<std::optional<Checked>> checked_read(SqliteStore::Impl& impl, const TableKey& key,
                                            ReadMode mode, bool decode) {
    CAUSTICS_TRY_ASSIGN(auto checked, impl.read([&](sqlite::Connection& db) {
        return read_checked(db, key, decode, !decode);
    }));
    if (!checked)
        return checked;
    if (checked->verdict.status != VerifyStatus::ok) {
        CAUSTICS_TRY(drop_corrupt(impl, key, decode, checked->verdict));
        return std::optional<Checked>();
    }
    const std::int64_t now = impl.now();
    if (mode == ReadMode::serve && impl.writer && touch_due(checked->row.last_access, now)) {
        // The table is good either way; a lost touch only makes it look older.
        if (auto touched = write_last_access(impl, key, now); !touched)
            log::warn("store: " + touched.error().message);
    }
    return checked;
}

}  // namespace

Result<bool> SqliteStore::touch_table(const TableKey& key) {
    if (!m_impl->writer)
        return tl::unexpected(m_impl->read_only_error("touch a table"));
    // Read first (a reader never waits for the writer): most hits find it recent.
    CAUSTICS_TRY_ASSIGN(const auto last_access, m_impl->read([&](sqlite::Connection& db) {
        return read_last_access(db, key);
    }));
    if (!last_access)
        return false;
    const std::int64_t now = m_impl->now();
    if (!touch_due(*last_access, now))
        return true;
    return write_last_access(*m_impl, key, now);
}

Result<std::optional<table::Table>> SqliteStore::get_table(const TableKey& key,
                                                           ReadMode mode) {
    CAUSTICS_TRY_ASSIGN(auto checked, checked_read(*m_impl, key, mode, true));
    if (!checked)
        return std::optional<table::Table>();
    return std::move(checked->table);
}

Result<std::optional<std::vector<std::uint8_t>>> SqliteStore::get_payload(const TableKey& key,
                                                                          ReadMode mode) {
    CAUSTICS_TRY_ASSIGN(auto checked, checked_read(*m_impl, key, mode, false));
    if (!checked)
        return std::optional<std::vector<std::uint8_t>>();
    return std::move(checked->bytes);
}

Result<VerifyResult> SqliteStore::verify_table(const TableKey& key) {
    CAUSTICS_TRY_ASSIGN(auto checked, m_impl->read([&](sqlite::Connection& db) {
        return read_checked(db, key, true, false);
    }));
    if (!checked)
        return VerifyResult{key, VerifyStatus::missing, "no table under this key"};
    return checked->verdict;
}

} // namespace caustics::store

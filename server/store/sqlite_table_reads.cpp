// SPDX-License-Identifier: Apache-2.0
// SqliteStore: checked table reads. A row whose payload fails its checks reads as a
// miss, is logged, counted (store_corrupt_entry) and deleted (ccache: a bad entry is a
// miss).
#include <string>

#include "common/util/log.h"
#include "server/store/payload_check.h"
#include "server/store/sqlite_store_impl.h"

namespace caustics::store {
namespace {

// A served table's last_access is rewritten at most this often (seconds), so that many
// fetches of one table do not each take the write lock.
constexpr std::int64_t k_touch_interval = 60;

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
    if (mode == ReadMode::serve && impl.writer &&
        checked->row.last_access < now - k_touch_interval) {
        auto touched = impl.write("touch a table", [&](sqlite::Connection& db) {
            auto stmt = db.prepare("UPDATE tables SET last_access = ? WHERE key = ?");
            if (!stmt)
                return Result<void>(tl::unexpected(stmt.error()));
            stmt->bind(1, now).bind_blob(2, key);
            return stmt->run();
        });
        // The table is good either way; a lost touch only makes it look older.
        if (!touched)
            log::warn("store: " + touched.error().message);
    }
    return checked;
}

}  // namespace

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

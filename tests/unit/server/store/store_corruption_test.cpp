// SPDX-License-Identifier: Apache-2.0
// Damaged and foreign files: corrupt blobs read as a miss (counted, deleted), future
// formats and schema versions are refused without touching the file, read-only opens
// refuse writes.
#include <bit>

#include "store_test_util.h"

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace caustics::store {
namespace {

using testing::TempDir;

// Replaces byte `offset` of `column` (in `table` rows matching `where`) by another value
// with a raw SQL UPDATE: 0x5A, or 0xA5 where it already was 0x5A.
std::string sql_flip(const char* table, const char* column, std::size_t offset,
                     const std::string& where) {
    const std::string o = std::to_string(offset + 1);  // substr is 1-based on blobs
    const std::string c = column;
    return std::string("UPDATE ") + table + " SET " + c + " = substr(" + c + ", 1, " + o +
           " - 1) || CASE WHEN substr(" + c + ", " + o + ", 1) = X'5A' THEN X'A5' ELSE "
           "X'5A' END || substr(" + c + ", " + o + " + 1) WHERE " + where;
}

void flip_payload_byte(const std::filesystem::path& db, const TableKey& key,
                       std::size_t offset) {
    ASSERT_EQ(testing::raw_exec(db, sql_flip("payloads", "data", offset,
                                             "key = " + testing::sql_blob(key))),
              SQLITE_OK);
}

// A simpler, exact byte flip: read the blob, xor one byte, write it back.
void xor_payload_byte(const std::filesystem::path& path, const TableKey& key,
                      std::size_t offset, std::uint8_t mask) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    sqlite3_blob* blob = nullptr;
    sqlite3_stmt* stmt = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT rowid FROM payloads WHERE key = ?", -1, &stmt,
                                 nullptr),
              SQLITE_OK);
    sqlite3_bind_blob(stmt, 1, key.data(), 16, SQLITE_STATIC);
    ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
    const sqlite3_int64 rowid = sqlite3_column_int64(stmt, 0);
    sqlite3_finalize(stmt);
    ASSERT_EQ(sqlite3_blob_open(db, "main", "payloads", "data", rowid, 1, &blob), SQLITE_OK);
    std::uint8_t byte = 0;
    ASSERT_EQ(sqlite3_blob_read(blob, &byte, 1, static_cast<int>(offset)), SQLITE_OK);
    byte ^= mask;
    ASSERT_EQ(sqlite3_blob_write(blob, &byte, 1, static_cast<int>(offset)), SQLITE_OK);
    sqlite3_blob_close(blob);
    sqlite3_close_v2(db);
}

TEST(StoreCorruption, FlippedPayloadByteIsAMissCountedAndDeleted) {
    TempDir dir;
    const auto path = dir / "cache.db";
    std::mt19937_64 rng(42);
    for (int trial = 0; trial < 6; ++trial) {
        auto store = testing::open_store(path);
        const auto t = testing::random_table(100 + trial, scene::Chain::R, 2000);
        const auto good = testing::random_table(200 + trial, scene::Chain::T, 2000);
        const auto payload = testing::put(*store, t);
        testing::put(*store, good);
        store.reset();
        const std::size_t offset = rng() % payload.size();
        xor_payload_byte(path, t.header().key, offset, static_cast<std::uint8_t>(1 + rng() % 255));

        store = testing::open_store(path);
        const auto before = store->read_stats().value().get(Statistic::store_corrupt_entry);
        EXPECT_EQ(store->verify_table(t.header().key).value().status,
                  VerifyStatus::checksum_mismatch)
            << "offset " << offset;
        EXPECT_TRUE(store->find_table(t.header().key).value());  // verify does not delete
        auto got = store->get_table(t.header().key, ReadMode::serve);
        ASSERT_TRUE(got) << got.error().message;
        EXPECT_FALSE(*got);  // a miss, not an error
        EXPECT_EQ(store->read_stats().value().get(Statistic::store_corrupt_entry), before + 1);
        EXPECT_FALSE(store->find_table(t.header().key).value());  // row removed
        // The other table is untouched and the file is healthy.
        auto other = store->get_table(good.header().key, ReadMode::inspect).value();
        ASSERT_TRUE(other);
        EXPECT_TRUE(testing::identical(*other, good));
        EXPECT_EQ(store->integrity_check().value(), "ok");
    }
}

TEST(StoreCorruption, SqlUpdateOfThePayloadIsDetectedByGetPayload) {
    TempDir dir;
    const auto path = dir / "cache.db";
    auto store = testing::open_store(path);
    const auto t = testing::random_table(7, scene::Chain::RR, 3000);
    const auto payload = testing::put(*store, t);
    flip_payload_byte(path, t.header().key, payload.size() / 2);
    EXPECT_FALSE(store->get_payload(t.header().key, ReadMode::inspect).value());
    EXPECT_EQ(store->read_stats().value().get(Statistic::store_corrupt_entry), 1);
    EXPECT_TRUE(store->list_tables(std::nullopt).value().empty());
}

TEST(StoreCorruption, RowChecksumRewrittenStillFailsTheDecode) {
    // Damage the payload AND fix up the row's checksum and size (as a buggy writer
    // might): the payload's own trailing checksum still catches it.
    TempDir dir;
    const auto path = dir / "cache.db";
    auto store = testing::open_store(path);
    const auto t = testing::random_table(8, scene::Chain::R, 1000);
    auto payload = testing::put(*store, t);
    xor_payload_byte(path, t.header().key, 40, 0x10);
    payload[40] ^= 0x10;
    const auto sum = static_cast<std::int64_t>(XXH3_64bits(payload.data(), payload.size()));
    ASSERT_EQ(testing::raw_exec(path, "UPDATE tables SET checksum = " + std::to_string(sum) +
                                          " WHERE key = " + testing::sql_blob(t.header().key)),
              SQLITE_OK);
    const auto verdict = store->verify_table(t.header().key).value();
    EXPECT_TRUE(verdict.status == VerifyStatus::undecodable ||
                verdict.status == VerifyStatus::header_mismatch)
        << verify_status_name(verdict.status) << ": " << verdict.message;
    EXPECT_FALSE(store->get_table(t.header().key, ReadMode::serve).value());
    EXPECT_EQ(store->read_stats().value().get(Statistic::store_corrupt_entry), 1);
}

TEST(StoreCorruption, FutureTableFormatVersionReadsAsAMiss) {
    TempDir dir;
    const auto path = dir / "cache.db";
    auto store = testing::open_store(path);
    // (a) The row says a newer format.
    const auto a = testing::random_table(1, scene::Chain::R, 500);
    testing::put(*store, a);
    ASSERT_EQ(testing::raw_exec(path, "UPDATE tables SET format_version = 99 WHERE key = " +
                                          testing::sql_blob(a.header().key)),
              SQLITE_OK);
    EXPECT_EQ(store->verify_table(a.header().key).value().status, VerifyStatus::format_newer);
    EXPECT_FALSE(store->get_table(a.header().key, ReadMode::serve).value());
    // (b) The payload itself is a (well-formed, checksummed) newer version.
    const auto b = testing::random_table(2, scene::Chain::R, 500);
    auto payload = testing::put(*store, b);
    payload[8] = 2;  // version := u32 after the 8-byte magic
    const std::uint64_t inner = XXH3_64bits(payload.data(), payload.size() - 8);
    for (int k = 0; k < 8; ++k)
        payload[payload.size() - 8 + k] = static_cast<std::uint8_t>(inner >> (8 * k));
    const auto row_sum = static_cast<std::int64_t>(XXH3_64bits(payload.data(), payload.size()));
    ASSERT_EQ(testing::raw_exec(path, "UPDATE payloads SET data = X'" +
                                          [&] {
                                              std::string hex;
                                              char buf[3];
                                              for (auto byte : payload) {
                                                  std::snprintf(buf, sizeof buf, "%02x", byte);
                                                  hex += buf;
                                              }
                                              return hex;
                                          }() + "' WHERE key = " +
                                          testing::sql_blob(b.header().key)),
              SQLITE_OK);
    ASSERT_EQ(testing::raw_exec(path, "UPDATE tables SET checksum = " +
                                          std::to_string(row_sum) + " WHERE key = " +
                                          testing::sql_blob(b.header().key)),
              SQLITE_OK);
    EXPECT_EQ(store->verify_table(b.header().key).value().status, VerifyStatus::format_newer);
    EXPECT_FALSE(store->get_table(b.header().key, ReadMode::serve).value());
    EXPECT_EQ(store->read_stats().value().get(Statistic::store_corrupt_entry), 2);
    EXPECT_TRUE(store->list_tables(std::nullopt).value().empty());
}

TEST(StoreCorruption, CorruptMeshIsAMissCountedAndDeleted) {
    TempDir dir;
    const auto path = dir / "cache.db";
    auto store = testing::open_store(path);
    const auto mesh = testing::random_mesh(3, 5);
    ASSERT_TRUE(store->put_mesh(mesh.hash, mesh.bytes));
    ASSERT_EQ(testing::raw_exec(path, sql_flip("mesh_data", "data", 100, "1")), SQLITE_OK);
    EXPECT_FALSE(store->get_mesh(mesh.hash).value());
    EXPECT_FALSE(store->has_mesh(mesh.hash).value());
    EXPECT_EQ(store->read_stats().value().get(Statistic::store_corrupt_entry), 1);
    EXPECT_TRUE(store->put_mesh(mesh.hash, mesh.bytes).value());  // re-upload works
}

TEST(StoreSchema, FutureSchemaVersionIsRefusedAndTheFileUntouched) {
    TempDir dir;
    const auto path = dir / "cache.db";
    {
        auto store = testing::open_store(path);
        testing::put(*store, testing::random_table(1, scene::Chain::R, 100));
    }
    ASSERT_EQ(testing::raw_exec(path, "PRAGMA user_version = 7"), SQLITE_OK);
    const auto before = testing::file_bytes(path);
    for (bool read_only : {false, true}) {
        OpenOptions options;
        options.read_only = read_only;
        auto store = SqliteStore::open(path, options);
        ASSERT_FALSE(store);
        EXPECT_EQ(store.error().code, ErrorCode::invalid_argument);
        EXPECT_NE(store.error().message.find("schema version 7 is newer"), std::string::npos)
            << store.error().message;
    }
    EXPECT_EQ(testing::file_bytes(path), before);
}

TEST(StoreSchema, ForeignAndNonDatabaseFilesAreRefused) {
    TempDir dir;
    const auto foreign = dir / "foreign.db";
    {
        sqlite3* db = nullptr;
        ASSERT_EQ(sqlite3_open(foreign.c_str(), &db), SQLITE_OK);
        ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE x(y)", nullptr, nullptr, nullptr), SQLITE_OK);
        sqlite3_close(db);
    }
    auto store = SqliteStore::open(foreign, OpenOptions{});
    ASSERT_FALSE(store);
    EXPECT_NE(store.error().message.find("not a caustics store"), std::string::npos);
    const auto text = dir / "text.db";
    std::ofstream(text) << "this is not a database, it is a text file of some length\n";
    auto bad = SqliteStore::open(text, OpenOptions{});
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().code, ErrorCode::io_error);
    OpenOptions no_create;
    no_create.create = false;
    auto missing = SqliteStore::open(dir / "absent.db", no_create);
    ASSERT_FALSE(missing);
    EXPECT_EQ(missing.error().code, ErrorCode::not_found);
    EXPECT_FALSE(std::filesystem::exists(dir / "absent.db"));
}

TEST(StoreReadOnly, RefusesEveryWriteAndStillReads) {
    TempDir dir;
    const auto path = dir / "cache.db";
    const auto t = testing::random_table(5, scene::Chain::T, 800);
    const auto mesh = testing::random_mesh(5, 3);
    {
        auto store = testing::open_store(path);
        testing::put(*store, t, {mesh.hash});
        ASSERT_TRUE(store->put_mesh(mesh.hash, mesh.bytes));
    }
    const auto before = testing::file_bytes(path);
    auto ro = testing::open_store(path, nullptr, true);
    ASSERT_TRUE(ro);
    EXPECT_TRUE(ro->read_only());
    auto back = ro->get_table(t.header().key, ReadMode::serve).value();
    ASSERT_TRUE(back);
    EXPECT_TRUE(testing::identical(*back, t));
    EXPECT_EQ(ro->list_tables(mesh.hash).value().size(), 1u);
    EXPECT_FALSE(ro->put_mesh(mesh.hash, mesh.bytes));
    EXPECT_FALSE(ro->put_table(make_table_record(t, {}, "x", 0), table::serialize(t)));
    EXPECT_FALSE(ro->evict_table(t.header().key));
    EXPECT_FALSE(ro->touch_table(t.header().key));
    EXPECT_FALSE(ro->evict_older_than(0, false));
    EXPECT_TRUE(ro->evict_older_than(0, true));  // a dry run only reads
    EXPECT_FALSE(ro->add_stat(Statistic::table_hit, 1));
    EXPECT_FALSE(ro->zero_stats());
    EXPECT_FALSE(ro->enqueue_job(JobRecord{}));
    EXPECT_FALSE(ro->recover_jobs());
    const auto err = ro->add_stat(Statistic::table_hit, 1).error();
    EXPECT_NE(err.message.find("read-only"), std::string::npos);
    EXPECT_TRUE(ro->find_table(t.header().key).value());
    ro.reset();
    EXPECT_EQ(testing::file_bytes(path), before);
    OpenOptions options;
    options.read_only = true;
    EXPECT_EQ(SqliteStore::open(dir / "absent.db", options).error().code,
              ErrorCode::not_found);
}

} // namespace
} // namespace caustics::store

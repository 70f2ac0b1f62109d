// SPDX-License-Identifier: Apache-2.0
// SqliteStore on a real file: mesh and table round trips, idempotence, bookkeeping
// fields, listing by mesh hash, statistics.
#include <algorithm>

#include "store_test_util.h"

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace caustics::store {
namespace {

using testing::FakeClock;
using testing::TempDir;

TEST(SqliteStore, MeshRoundTripIsIdempotentAndVerified) {
    TempDir dir;
    auto store = testing::open_store(dir / "cache.db");
    ASSERT_TRUE(store);
    for (std::uint64_t trial = 0; trial < 5; ++trial) {
        const auto mesh = testing::random_mesh(trial, 1 + trial * 7);
        ASSERT_EQ(store->has_mesh(mesh.hash).value(), false);
        EXPECT_EQ(store->put_mesh(mesh.hash, mesh.bytes).value(), true);
        EXPECT_EQ(store->put_mesh(mesh.hash, mesh.bytes).value(), false);  // idempotent
        EXPECT_EQ(store->has_mesh(mesh.hash).value(), true);
        auto back = store->get_mesh(mesh.hash);
        ASSERT_TRUE(back && *back);
        EXPECT_EQ(**back, mesh.bytes);
        auto record = store->find_mesh(mesh.hash).value();
        ASSERT_TRUE(record);
        EXPECT_EQ(record->triangles, 1 + trial * 7);
        EXPECT_EQ(record->bytes, mesh.bytes.size());
    }
    EXPECT_EQ(store->list_meshes().value().size(), 5u);
    const auto stats = store->read_stats().value();
    EXPECT_EQ(stats.get(Statistic::mesh_stored), 5);
    EXPECT_EQ(stats.get(Statistic::mesh_duplicate), 5);
}

TEST(SqliteStore, PutMeshRejectsWrongHashAndBrokenGrammar) {
    TempDir dir;
    auto store = testing::open_store(dir / "cache.db");
    const auto a = testing::random_mesh(1, 3);
    const auto b = testing::random_mesh(2, 3);
    auto wrong = store->put_mesh(b.hash, a.bytes);
    ASSERT_FALSE(wrong);
    EXPECT_EQ(wrong.error().code, ErrorCode::invalid_argument);
    std::vector<std::uint8_t> truncated(a.bytes.begin(), a.bytes.end() - 8);
    auto cut = store->put_mesh(a.hash, truncated);
    ASSERT_FALSE(cut);
    EXPECT_EQ(cut.error().code, ErrorCode::invalid_argument);
    std::vector<std::uint8_t> retagged = a.bytes;
    retagged[0] = 'X';
    EXPECT_FALSE(store->put_mesh(a.hash, retagged));
    EXPECT_FALSE(store->has_mesh(a.hash).value());
    EXPECT_FALSE(store->has_mesh(b.hash).value());
    const MeshHash hashes[] = {a.hash, b.hash};
    ASSERT_TRUE(store->put_mesh(b.hash, b.bytes));
    EXPECT_EQ(store->missing_meshes(hashes).value(), std::vector<MeshHash>{a.hash});
}

TEST(SqliteStore, TablesRoundTripBitIdenticalAcrossReopen) {
    TempDir dir;
    FakeClock clock;
    const scene::Chain chains[] = {scene::Chain::R, scene::Chain::T, scene::Chain::RR,
                                   scene::Chain::TT};
    std::vector<table::Table> tables;
    for (std::uint64_t trial = 0; trial < 12; ++trial)
        tables.push_back(testing::random_table(trial, chains[trial % 4], 3000));
    const auto mesh = testing::random_mesh(9, 4);
    {
        auto store = testing::open_store(dir / "cache.db", &clock);
        for (const auto& t : tables) {
            const auto payload = testing::put(*store, t, {mesh.hash});
            auto row = store->find_table(t.header().key).value();
            ASSERT_TRUE(row);
            EXPECT_EQ(row->payload_bytes, payload.size());
            EXPECT_EQ(row->checksum, XXH3_64bits(payload.data(), payload.size()));
            EXPECT_EQ(row->entries, t.entry_count());
            EXPECT_EQ(row->format_version, table::k_table_format_version);
            EXPECT_EQ(row->created_at, clock.now->load());
            EXPECT_EQ(row->chain, t.chain());
            EXPECT_EQ(row->res, t.res());
            EXPECT_EQ(row->params, t.header().parameters);
            EXPECT_EQ(row->mesh_hashes, std::vector<MeshHash>{mesh.hash});
            EXPECT_EQ(row->compute_seconds, 1.5);
            EXPECT_EQ(row->producer, "test");
        }
    }
    auto store = testing::open_store(dir / "cache.db", &clock);
    for (const auto& t : tables) {
        auto back = store->get_table(t.header().key, ReadMode::inspect);
        ASSERT_TRUE(back && *back) << (back ? "missing" : back.error().message);
        EXPECT_TRUE(testing::identical(**back, t));
        auto payload = store->get_payload(t.header().key, ReadMode::inspect).value();
        ASSERT_TRUE(payload);
        EXPECT_EQ(*payload, table::serialize(t));
        EXPECT_EQ(store->verify_table(t.header().key).value().status, VerifyStatus::ok);
    }
    TableKey absent{};
    absent[0] = 0xAB;
    EXPECT_FALSE(store->get_table(absent, ReadMode::serve).value());
    EXPECT_EQ(store->verify_table(absent).value().status, VerifyStatus::missing);
    EXPECT_EQ(store->list_tables(std::nullopt).value().size(), tables.size());
    EXPECT_EQ(store->integrity_check().value(), "ok");
}

TEST(SqliteStore, PutTableReplacesAndRejectsMismatchedRecords) {
    TempDir dir;
    auto store = testing::open_store(dir / "cache.db");
    const auto t = testing::random_table(1, scene::Chain::R, 500);
    const auto payload = table::serialize(t);
    auto record = make_table_record(t, {}, "test", 0.0);
    ASSERT_TRUE(store->put_table(record, payload));
    ASSERT_TRUE(store->put_table(record, payload));  // replace: still one row
    EXPECT_EQ(store->list_tables(std::nullopt).value().size(), 1u);
    EXPECT_EQ(store->read_stats().value().get(Statistic::table_stored), 2);

    auto other = record;
    other.key[3] ^= 1;
    EXPECT_EQ(store->put_table(other, payload).error().code, ErrorCode::invalid_argument);
    other = record;
    other.res += 1;
    EXPECT_FALSE(store->put_table(other, payload));
    other = record;
    other.chain = scene::Chain::T;
    EXPECT_FALSE(store->put_table(other, payload));
    std::vector<std::uint8_t> garbage(64, 7);
    EXPECT_FALSE(store->put_table(record, garbage));
    EXPECT_EQ(store->list_tables(std::nullopt).value().size(), 1u);
}

TEST(SqliteStore, PayloadsLargerThanOneValueAreRefusedClearly) {
    TempDir dir;
    OpenOptions options;
    options.max_value_bytes = 64 * 1024;
    auto opened = SqliteStore::open(dir / "cache.db", options);
    ASSERT_TRUE(opened);
    auto& store = **opened;
    const auto small = testing::random_table(1, scene::Chain::R, 100, 8);
    const auto large = testing::random_table(2, scene::Chain::R, 40'000, 32);
    const auto payload = table::serialize(large);
    ASSERT_GT(payload.size(), 64u * 1024);
    testing::put(store, small);
    auto refused = store.put_table(make_table_record(large, {}, "test", 0), payload);
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, ErrorCode::invalid_argument);
    EXPECT_NE(refused.error().message.find("more than the 65536 bytes"), std::string::npos)
        << refused.error().message;
    EXPECT_FALSE(store.find_table(large.header().key).value());
    EXPECT_TRUE(store.find_table(small.header().key).value());
}

TEST(SqliteStore, ListsTablesByMeshHash) {
    TempDir dir;
    auto store = testing::open_store(dir / "cache.db");
    const auto m1 = testing::random_mesh(1, 2), m2 = testing::random_mesh(2, 2);
    const auto a = testing::random_table(10, scene::Chain::R, 100);
    const auto b = testing::random_table(11, scene::Chain::T, 100);
    const auto c = testing::random_table(12, scene::Chain::RR, 100);
    testing::put(*store, a, {m1.hash});
    testing::put(*store, b, {m2.hash});
    testing::put(*store, c, {m1.hash, m2.hash});
    auto keys = [](const std::vector<TableRecord>& rows) {
        std::vector<TableKey> out;
        for (const auto& r : rows)
            out.push_back(r.key);
        std::sort(out.begin(), out.end());
        return out;
    };
    auto expect = [](std::vector<TableKey> k) {
        std::sort(k.begin(), k.end());
        return k;
    };
    EXPECT_EQ(keys(store->list_tables(m1.hash).value()),
              expect({a.header().key, c.header().key}));
    EXPECT_EQ(keys(store->list_tables(m2.hash).value()),
              expect({b.header().key, c.header().key}));
    const auto row = store->find_table(c.header().key).value();
    ASSERT_TRUE(row);
    EXPECT_EQ(row->mesh_hashes, (std::vector<MeshHash>{m1.hash, m2.hash}));
}

TEST(SqliteStore, ServeReadsTouchLastAccessAtMostOncePerMinute) {
    TempDir dir;
    FakeClock clock;
    auto store = testing::open_store(dir / "cache.db", &clock);
    const auto t = testing::random_table(3, scene::Chain::R, 200);
    testing::put(*store, t);
    const std::int64_t t0 = clock.now->load();
    clock.advance(30);
    ASSERT_TRUE(store->get_table(t.header().key, ReadMode::serve).value());
    EXPECT_EQ(store->find_table(t.header().key).value()->last_access, t0);
    clock.advance(100);
    ASSERT_TRUE(store->get_table(t.header().key, ReadMode::inspect).value());
    EXPECT_EQ(store->find_table(t.header().key).value()->last_access, t0);
    ASSERT_TRUE(store->get_payload(t.header().key, ReadMode::serve).value());
    EXPECT_EQ(store->find_table(t.header().key).value()->last_access, t0 + 130);
    EXPECT_EQ(store->find_table(t.header().key).value()->created_at, t0);
}

TEST(SqliteStore, TouchTableMovesLastAccessAtMostOncePerMinute) {
    TempDir dir;
    FakeClock clock;
    auto store = testing::open_store(dir / "cache.db", &clock);
    const auto t = testing::random_table(4, scene::Chain::R, 200);
    testing::put(*store, t);
    const TableKey key = t.header().key;
    const std::int64_t t0 = clock.now->load();
    clock.advance(k_touch_interval_seconds);  // not older than a minute yet
    EXPECT_TRUE(store->touch_table(key).value());
    EXPECT_EQ(store->find_table(key).value()->last_access, t0);
    clock.advance(1);
    EXPECT_TRUE(store->touch_table(key).value());
    EXPECT_EQ(store->find_table(key).value()->last_access, t0 + k_touch_interval_seconds + 1);
    EXPECT_EQ(store->find_table(key).value()->created_at, t0);
    TableKey other = key;
    other[0] ^= 0xff;
    EXPECT_FALSE(store->touch_table(other).value());  // no such table
    EXPECT_FALSE(store->find_table(other).value());
}

TEST(SqliteStore, StatisticsPersistAndZero) {
    TempDir dir;
    {
        auto store = testing::open_store(dir / "cache.db");
        ASSERT_TRUE(store->add_stat(Statistic::table_hit, 3));
        ASSERT_TRUE(store->add_stat(Statistic::bytes_served, 1'000'000'000'000));
        ASSERT_TRUE(store->add_stat(Statistic::table_hit, 2));
    }
    auto store = testing::open_store(dir / "cache.db");
    auto stats = store->read_stats().value();
    EXPECT_EQ(stats.get(Statistic::table_hit), 5);
    EXPECT_EQ(stats.get(Statistic::bytes_served), 1'000'000'000'000);
    EXPECT_EQ(stats.get(Statistic::table_miss), 0);
    ASSERT_TRUE(store->zero_stats());
    EXPECT_EQ(store->read_stats().value().get(Statistic::table_hit), 0);
}

TEST(Statistic, DescriptionTableIsCompleteAndNamesAreUnique) {
    const auto infos = statistic_infos();
    ASSERT_EQ(infos.size(), k_max_statistic_id);
    for (std::uint32_t id = 1; id <= k_max_statistic_id; ++id) {
        const auto info = statistic_info(id);
        ASSERT_TRUE(info);
        EXPECT_EQ(static_cast<std::uint32_t>(info->id), id);
        EXPECT_EQ(statistic_from_name(info->name), info->id);
        EXPECT_FALSE(info->description.empty());
    }
    EXPECT_FALSE(statistic_info(0));
    EXPECT_FALSE(statistic_info(k_max_statistic_id + 1));
    // Ids are storage: these must never change (a renumbering would misread old files).
    EXPECT_EQ(static_cast<int>(Statistic::table_hit), 1);
    EXPECT_EQ(static_cast<int>(Statistic::store_corrupt_entry), 5);
    EXPECT_EQ(static_cast<int>(Statistic::tables_served), 16);
}

TEST(SqliteStore, SummaryCountsWhatIsStored) {
    TempDir dir;
    auto store = testing::open_store(dir / "cache.db");
    const auto a = testing::random_table(1, scene::Chain::R, 1000);
    const auto b = testing::random_table(2, scene::Chain::RT, 1000);
    const auto pa = testing::put(*store, a);
    const auto pb = testing::put(*store, b);
    const auto mesh = testing::random_mesh(1, 10);
    ASSERT_TRUE(store->put_mesh(mesh.hash, mesh.bytes));
    const auto s = store->summarize().value();
    EXPECT_EQ(s.tables, 2u);
    EXPECT_EQ(s.table_entries, a.entry_count() + b.entry_count());
    EXPECT_EQ(s.table_bytes, pa.size() + pb.size());
    EXPECT_EQ(s.meshes, 1u);
    EXPECT_EQ(s.mesh_bytes, mesh.bytes.size());
    EXPECT_EQ(s.schema_version, 1);
    EXPECT_GE(s.file_bytes, pa.size() + pb.size());
}

TEST(StoreKeys, HexRoundTrip) {
    std::mt19937_64 rng(5);
    for (int trial = 0; trial < 20; ++trial) {
        TableKey key;
        for (auto& b : key)
            b = static_cast<std::uint8_t>(rng());
        const std::string hex = key_to_hex(key);
        EXPECT_EQ(hex.size(), 32u);
        EXPECT_EQ(key_from_hex(hex), key);
    }
    EXPECT_FALSE(key_from_hex("abc"));
    EXPECT_FALSE(key_from_hex(std::string(32, 'g')));
}

} // namespace
} // namespace caustics::store

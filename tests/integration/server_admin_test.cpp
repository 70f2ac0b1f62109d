// SPDX-License-Identifier: Apache-2.0
// caustics-server's maintenance answers over loopback, on a store with a test clock:
// ListMeshes (sizes, creation times, the tables using each mesh, unused meshes), the
// producer and store totals in TableInfo / GetStats, inspection streams that count
// nothing, last_access touched by hits served from memory, and the meshes EvictTables
// removes with old tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <memory>

#include "common/scene/mesh_hash.h"
#include "common/table/table_io.h"
#include "server/service/convert.h"
#include "server/store/migrations.h"
#include "tests/integration/server_harness.h"

namespace caustics::testing {
namespace {

using scene::Chain;

constexpr std::int64_t k_t0 = 1'700'000'000;  // unix seconds at the start of each test
constexpr std::int64_t k_day = 86400;

std::uint64_t counter(const v1::GetStatsResponse& s, const std::string& name) {
    for (const auto& c : s.counters())
        if (c.name() == name)
            return c.value();
    ADD_FAILURE() << "no counter " << name;
    return 0;
}

// A server whose store reads `*now` as its clock, and keeps payloads in memory for an
// hour (so that every hit after the first read comes from memory), each hit checking
// whether the table's last_access is due (the clock jumps between hits).
struct ClockedServer {
    std::shared_ptr<std::atomic<std::int64_t>> now =
        std::make_shared<std::atomic<std::int64_t>>(k_t0);
    TempDir dir;
    std::unique_ptr<InProcessServer> server;

    explicit ClockedServer(std::string producer = "caustics-server") {
        service::CoreOptions core;
        core.payload_cache_ttl = std::chrono::seconds(3600);
        core.touch_check_interval = std::chrono::milliseconds(0);
        core.scheduler.producer = std::move(producer);
        store::OpenOptions open;
        open.clock = [clock = now] { return clock->load(); };
        server = std::make_unique<InProcessServer>(dir.path() / "cache.db", core,
                                                   service::HostOptions{}, open);
    }
};

v1::TableInfo table_info(Stub& stub, const std::string& key) {
    v1::GetTableInfoRequest req;
    req.set_table_key(key);
    v1::TableInfo info;
    auto ctx = context();
    const grpc::Status s = stub.GetTableInfo(ctx.get(), req, &info);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return info;
}

v1::ListMeshesResponse list_meshes(Stub& stub) {
    v1::ListMeshesResponse out;
    auto ctx = context();
    const grpc::Status s = stub.ListMeshes(ctx.get(), v1::ListMeshesRequest{}, &out);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return out;
}

v1::EvictTablesResponse evict_older_than(Stub& stub, std::int64_t seconds, bool dry_run) {
    v1::EvictTablesRequest req;
    req.set_older_than_seconds(seconds);
    req.set_dry_run(dry_run);
    v1::EvictTablesResponse out;
    auto ctx = context();
    const grpc::Status s = stub.EvictTables(ctx.get(), req, &out);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return out;
}

std::string hash_bytes_of(const geometry::Mesh& mesh) {
    return service::mesh_hash_bytes(scene::hash_mesh(mesh));
}

std::string key_of(Stub& stub, const scene::Scene& sc) {
    v1::RequestPrecomputeResponse resp;
    EXPECT_TRUE(request(stub, spec_of(sc, Chain::R), &resp).ok());
    return resp.table_key();
}

TEST(ServerAdmin, ListMeshesShowsSizesTimesUsersAndUnusedMeshes) {
    ClockedServer s;
    auto stub = s.server->stub();
    const scene::Scene plane = load_scene_json(mirror_scene_json("plane_low.obj", 32, 1e-2));
    const scene::Scene ball = load_scene_json(mirror_scene_json("ball80.obj", 32, 1e-2));
    obtain_table(*stub, plane, Chain::R);
    const std::string key = key_of(*stub, plane);  // a hit now
    s.now->store(k_t0 + 5);
    ASSERT_TRUE(upload_mesh(*stub, ball.meshes[0]).ok());  // stored, used by no table

    const v1::ListMeshesResponse list = list_meshes(*stub);
    ASSERT_EQ(list.meshes_size(), 2);
    EXPECT_LT(list.meshes(0).mesh_hash(), list.meshes(1).mesh_hash());  // ordered by hash
    for (const v1::MeshInfo& m : list.meshes()) {
        const bool is_plane = m.mesh_hash() == hash_bytes_of(plane.meshes[0]);
        const geometry::Mesh& mesh = is_plane ? plane.meshes[0] : ball.meshes[0];
        EXPECT_EQ(m.mesh_hash(), hash_bytes_of(mesh));
        EXPECT_EQ(m.triangles(), mesh.triangle_count());
        EXPECT_EQ(m.bytes(), scene::canonical_mesh_bytes(mesh).size());
        EXPECT_EQ(m.created_unix_ms(), (is_plane ? k_t0 : k_t0 + 5) * 1000);
        ASSERT_EQ(m.table_keys_size(), is_plane ? 1 : 0);
        if (is_plane) {
            EXPECT_EQ(m.table_keys(0), key);
        }
    }
}

TEST(ServerAdmin, TableInfoCarriesTheProducerAndStatsTheStoreTotals) {
    ClockedServer s("caustics-server 9.8.7-test");
    auto stub = s.server->stub();
    const scene::Scene sc = load_scene_json(mirror_scene_json("plane_low.obj", 32, 1e-2));
    const std::vector<std::uint8_t> bytes = obtain_table(*stub, sc, Chain::R);
    const auto decoded = table::deserialize(bytes);
    ASSERT_TRUE(decoded.has_value());
    const std::string key = key_of(*stub, sc);

    EXPECT_EQ(table_info(*stub, key).producer(), "caustics-server 9.8.7-test");
    v1::ListTablesResponse tables;
    auto ctx = context();
    ASSERT_TRUE(stub->ListTables(ctx.get(), v1::ListTablesRequest{}, &tables).ok());
    ASSERT_EQ(tables.tables_size(), 1);
    EXPECT_EQ(tables.tables(0).producer(), "caustics-server 9.8.7-test");

    const v1::GetStatsResponse st = stats(*stub);
    EXPECT_EQ(st.table_entries(), decoded->entry_count());
    EXPECT_EQ(st.schema_version(), static_cast<std::uint32_t>(store::k_schema_version));
    EXPECT_EQ(st.jobs_unfinished(), 0u);
    // The DB file: whole pages, at least one per table row, payload and mesh.
    EXPECT_GT(st.file_bytes(), bytes.size());
    EXPECT_EQ(st.file_bytes() % 512, 0u);
    const auto summary = s.server->core().store().summarize();
    ASSERT_TRUE(summary.has_value());
    EXPECT_EQ(st.file_bytes(), summary->file_bytes);
}

TEST(ServerAdmin, InspectionStreamsCountNothingAndHitsFromMemoryTouchTheTable) {
    ClockedServer s;
    auto stub = s.server->stub();
    const scene::Scene sc = load_scene_json(mirror_scene_json("plane_low.obj", 32, 1e-2));
    const std::vector<std::uint8_t> served = obtain_table(*stub, sc, Chain::R);  // in memory
    const std::string key = key_of(*stub, sc);
    v1::GetStatsResponse st = stats(*stub);
    ASSERT_EQ(st.bytes_served(), served.size());
    ASSERT_EQ(counter(st, "tables_served"), 1u);
    ASSERT_EQ(table_info(*stub, key).last_access_unix_ms(), k_t0 * 1000);

    // An hour later, an inspection read: the same bytes, nothing counted or touched.
    s.now->store(k_t0 + 3600);
    std::vector<std::uint8_t> inspected;
    ASSERT_TRUE(fetch(*stub, key, &inspected, 0, nullptr, true).ok());
    EXPECT_EQ(inspected, served);
    st = stats(*stub);
    EXPECT_EQ(st.bytes_served(), served.size());
    EXPECT_EQ(counter(st, "tables_served"), 1u);
    EXPECT_EQ(table_info(*stub, key).last_access_unix_ms(), k_t0 * 1000);
    EXPECT_EQ(evict_older_than(*stub, 1800, true).evicted_keys_size(), 1);  // looks unused

    // A real fetch, served from memory: counted, and the table's last_access moves.
    std::vector<std::uint8_t> again;
    ASSERT_TRUE(fetch(*stub, key, &again).ok());
    EXPECT_EQ(again, served);
    st = stats(*stub);
    EXPECT_EQ(st.bytes_served(), 2 * served.size());
    EXPECT_EQ(counter(st, "tables_served"), 2u);
    EXPECT_EQ(table_info(*stub, key).last_access_unix_ms(), (k_t0 + 3600) * 1000);

    // A RequestPrecompute hit (from memory as well) touches it too, so that an age-based
    // eviction sees the use; within a minute of the last touch nothing is rewritten.
    s.now->store(k_t0 + 7200);
    key_of(*stub, sc);
    EXPECT_EQ(table_info(*stub, key).last_access_unix_ms(), (k_t0 + 7200) * 1000);
    s.now->store(k_t0 + 7230);
    key_of(*stub, sc);
    EXPECT_EQ(table_info(*stub, key).last_access_unix_ms(), (k_t0 + 7200) * 1000);
    EXPECT_EQ(evict_older_than(*stub, 1800, true).evicted_keys_size(), 0);
    EXPECT_EQ(counter(stats(*stub), "table_hit"), 3u);
}

TEST(ServerAdmin, EvictByAgeReportsTheMeshesItRemoves) {
    ClockedServer s;
    auto stub = s.server->stub();
    const scene::Scene plane = load_scene_json(mirror_scene_json("plane_low.obj", 32, 1e-2));
    const scene::Scene ball = load_scene_json(mirror_scene_json("ball80.obj", 32, 1e-2));
    const scene::Scene bunny = load_scene_json(mirror_scene_json("bunny200.obj", 32, 1e-2));
    const std::vector<std::uint8_t> table = obtain_table(*stub, plane, Chain::R);
    const std::string key = key_of(*stub, plane);
    ASSERT_TRUE(upload_mesh(*stub, ball.meshes[0]).ok());  // old and unused
    s.now->store(k_t0 + 40 * k_day);
    ASSERT_TRUE(upload_mesh(*stub, bunny.meshes[0]).ok());  // unused but recent: kept

    // Expected: the old table, then the two old meshes nothing uses any more.
    std::vector<const geometry::Mesh*> gone = {&plane.meshes[0], &ball.meshes[0]};
    std::sort(gone.begin(), gone.end(),
              [](auto* a, auto* b) { return hash_bytes_of(*a) < hash_bytes_of(*b); });
    std::uint64_t bytes = table.size();
    for (const geometry::Mesh* m : gone)
        bytes += scene::canonical_mesh_bytes(*m).size();
    for (const bool dry_run : {true, false}) {
        SCOPED_TRACE(dry_run ? "dry run" : "real");
        const v1::EvictTablesResponse out = evict_older_than(*stub, 30 * k_day, dry_run);
        EXPECT_EQ(out.dry_run(), dry_run);
        ASSERT_EQ(out.evicted_keys_size(), 1);
        EXPECT_EQ(out.evicted_keys(0), key);
        ASSERT_EQ(out.evicted_meshes_size(), 2);
        for (int k = 0; k < 2; ++k) {
            const v1::MeshInfo& m = out.evicted_meshes(k);
            EXPECT_EQ(m.mesh_hash(), hash_bytes_of(*gone[k]));
            EXPECT_EQ(m.triangles(), gone[k]->triangle_count());
            EXPECT_EQ(m.bytes(), scene::canonical_mesh_bytes(*gone[k]).size());
            EXPECT_EQ(m.created_unix_ms(), k_t0 * 1000);
            EXPECT_EQ(m.table_keys_size(), 0);
        }
        EXPECT_EQ(out.bytes_freed(), bytes);
        EXPECT_EQ(list_meshes(*stub).meshes_size(), dry_run ? 3 : 1);
    }
    const v1::ListMeshesResponse left = list_meshes(*stub);
    ASSERT_EQ(left.meshes_size(), 1);
    EXPECT_EQ(left.meshes(0).mesh_hash(), hash_bytes_of(bunny.meshes[0]));
    EXPECT_EQ(counter(stats(*stub), "mesh_evicted"), 2u);

    // Evicting by key keeps the meshes: none are reported.
    obtain_table(*stub, bunny, Chain::R);
    v1::EvictTablesRequest by_key;
    by_key.add_table_keys(key_of(*stub, bunny));
    v1::EvictTablesResponse out;
    auto ctx = context();
    ASSERT_TRUE(stub->EvictTables(ctx.get(), by_key, &out).ok());
    EXPECT_EQ(out.evicted_keys_size(), 1);
    EXPECT_EQ(out.evicted_meshes_size(), 0);
    EXPECT_EQ(list_meshes(*stub).meshes_size(), 1);
}

}  // namespace
}  // namespace caustics::testing

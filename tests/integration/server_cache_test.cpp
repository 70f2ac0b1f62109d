// SPDX-License-Identifier: Apache-2.0
// caustics-server over loopback with a real SQLite file: first request -> miss and one
// computation, second -> hit and none; concurrent identical requests -> one job; a served
// table equals compute_table in this process byte for byte; restart keeps everything;
// list / inspect / verify / evict.
#include <gtest/gtest.h>

#include <barrier>
#include <thread>

#include "common/bounds/table_key.h"
#include "common/table/table_io.h"
#include "server/service/convert.h"
#include "tests/integration/server_harness.h"

namespace caustics::testing {
namespace {

using scene::Chain;

std::uint64_t counter(const v1::GetStatsResponse& s, const std::string& name) {
    for (const auto& c : s.counters())
        if (c.name() == name)
            return c.value();
    ADD_FAILURE() << "no counter " << name;
    return 0;
}

TEST(ServerCache, FirstRequestMissesAndComputesSecondHits) {
    TempDir dir;
    InProcessServer server(dir.path() / "cache.db");
    auto stub = server.stub();
    const scene::Scene sc = load_scene_json(mirror_scene_json("plane_low.obj", 64, 1e-2));

    // Nothing yet: the mesh is missing, the counters are zero.
    EXPECT_EQ(upload_missing(*stub, sc, Chain::R), 1);
    EXPECT_EQ(upload_missing(*stub, sc, Chain::R), 0);  // idempotent: now present
    v1::GetStatsResponse s = stats(*stub);
    EXPECT_EQ(s.hits(), 0u);
    EXPECT_EQ(s.misses(), 0u);
    EXPECT_EQ(s.meshes(), 1u);

    v1::RequestPrecomputeResponse first;
    ASSERT_TRUE(request(*stub, spec_of(sc, Chain::R), &first).ok());
    EXPECT_EQ(first.state(), v1::TABLE_STATE_PENDING);
    EXPECT_NE(first.job_id(), 0u);
    EXPECT_FALSE(first.coalesced());
    EXPECT_EQ(first.table_format_version(), table::k_table_format_version);
    // The server's key is the one the worker derives from its full scene.
    const table::TableKey local_key =
        bounds::table_key(sc, bounds::TableSpec{Chain::R, 0, 0}, bounds::bound_params_of(sc));
    EXPECT_EQ(first.table_key(), service::key_bytes(local_key));
    EXPECT_EQ(first.key_description(),
              bounds::describe_table_key(sc, bounds::TableSpec{Chain::R, 0, 0},
                                         bounds::bound_params_of(sc)));

    const auto progress = watch(*stub, first.table_key());
    ASSERT_FALSE(progress.empty());
    EXPECT_EQ(progress.back().state(), v1::JOB_STATE_SUCCEEDED);
    EXPECT_EQ(progress.back().triangles_done(), progress.back().triangles_total());
    EXPECT_EQ(progress.back().triangles_total(), sc.meshes[0].usable_triangle_count());
    for (std::size_t k = 1; k < progress.size(); ++k)
        EXPECT_GE(progress[k].triangles_done(), progress[k - 1].triangles_done());
    s = stats(*stub);
    EXPECT_EQ(s.misses(), 1u);
    EXPECT_EQ(s.hits(), 0u);
    EXPECT_EQ(s.computed(), 1u);
    EXPECT_EQ(s.tables(), 1u);

    // The served table is the in-process one, byte for byte.
    std::vector<std::uint8_t> bytes;
    ASSERT_TRUE(fetch(*stub, first.table_key(), &bytes).ok());
    EXPECT_EQ(bytes, table::serialize(local_table(sc, Chain::R)));
    ASSERT_TRUE(table::deserialize(bytes).has_value());

    // Second request (another client): a hit, nothing computed.
    auto other = server.stub();
    v1::RequestPrecomputeResponse second;
    ASSERT_TRUE(request(*other, spec_of(sc, Chain::R), &second).ok());
    EXPECT_EQ(second.state(), v1::TABLE_STATE_COMPLETE);
    EXPECT_EQ(second.job_id(), 0u);
    EXPECT_EQ(second.table_key(), first.table_key());
    s = stats(*other);
    EXPECT_EQ(s.hits(), 1u);
    EXPECT_EQ(s.misses(), 1u);
    EXPECT_EQ(s.computed(), 1u);
    EXPECT_EQ(s.bytes_served(), bytes.size());
    EXPECT_EQ(counter(s, "job_queued"), 1u);
    EXPECT_EQ(counter(s, "tables_served"), 1u);

    // GetTableInfo describes it; sizes match what was streamed.
    v1::GetTableInfoRequest info_req;
    info_req.set_table_key(first.table_key());
    v1::TableInfo info;
    auto ctx = context();
    ASSERT_TRUE(stub->GetTableInfo(ctx.get(), info_req, &info).ok());
    EXPECT_EQ(info.state(), v1::TABLE_STATE_COMPLETE);
    EXPECT_EQ(info.serialized_bytes(), bytes.size());
    EXPECT_EQ(info.grid_resolution(), 64u);
    EXPECT_EQ(info.chain(), v1::CHAIN_R);
    EXPECT_EQ(info.band_count(), service::band_count(bytes.size()));
    ASSERT_EQ(info.mesh_hashes_size(), 1);
    EXPECT_EQ(info.mesh_hashes(0), service::mesh_hash_bytes(scene::hash_mesh(sc.meshes[0])));
}

TEST(ServerCache, ConcurrentIdenticalRequestsShareOneJob) {
    TempDir dir;
    InProcessServer server(dir.path() / "cache.db");
    const scene::Scene sc = load_scene_json(mirror_scene_json("plane1k.obj", 64, 1e-2));
    upload_missing(*server.stub(), sc, Chain::R);

    constexpr int k_clients = 4;
    std::vector<v1::RequestPrecomputeResponse> responses(k_clients);
    std::vector<grpc::Status> status(k_clients);
    std::barrier start(k_clients);
    std::vector<std::thread> clients;
    for (int c = 0; c < k_clients; ++c)
        clients.emplace_back([&, c] {
            auto stub = server.stub();  // a separate channel per client
            const v1::PrecomputeSpec spec = spec_of(sc, Chain::R);
            start.arrive_and_wait();
            status[c] = request(*stub, spec, &responses[c]);
        });
    for (auto& t : clients)
        t.join();
    int queued = 0, coalesced = 0, hits = 0;
    std::uint64_t job = 0;
    for (int c = 0; c < k_clients; ++c) {
        ASSERT_TRUE(status[c].ok()) << status[c].error_message();
        EXPECT_EQ(responses[c].table_key(), responses[0].table_key());
        if (responses[c].state() == v1::TABLE_STATE_COMPLETE) {
            ++hits;
            continue;
        }
        (responses[c].coalesced() ? coalesced : queued)++;
        if (job == 0)
            job = responses[c].job_id();
        EXPECT_EQ(responses[c].job_id(), job);  // every pending reply names the same job
    }
    EXPECT_EQ(queued, 1);
    std::printf("concurrent requests: %d queued, %d coalesced, %d hits\n", queued, coalesced,
                hits);
    auto stub = server.stub();
    watch(*stub, responses[0].table_key());
    const v1::GetStatsResponse s = stats(*stub);
    EXPECT_EQ(s.computed(), 1u);
    EXPECT_EQ(counter(s, "job_queued"), 1u);
    EXPECT_EQ(s.misses() + s.hits(), static_cast<std::uint64_t>(k_clients));
    EXPECT_EQ(s.hits(), static_cast<std::uint64_t>(hits));
}

TEST(ServerCache, RestartKeepsTablesMeshesAndCounters) {
    TempDir dir;
    const auto db = dir.path() / "cache.db";
    const scene::Scene sc = load_scene_json(mirror_scene_json("plane_low.obj", 32, 1e-2));
    std::vector<std::uint8_t> before;
    {
        InProcessServer server(db);
        before = obtain_table(*server.stub(), sc, Chain::R);
    }
    InProcessServer server(db);
    auto stub = server.stub();
    EXPECT_EQ(upload_missing(*stub, sc, Chain::R), 0);  // the mesh survived
    v1::RequestPrecomputeResponse resp;
    ASSERT_TRUE(request(*stub, spec_of(sc, Chain::R), &resp).ok());
    EXPECT_EQ(resp.state(), v1::TABLE_STATE_COMPLETE);
    std::vector<std::uint8_t> after;
    ASSERT_TRUE(fetch(*stub, resp.table_key(), &after).ok());
    EXPECT_EQ(after, before);
    const v1::GetStatsResponse s = stats(*stub);
    EXPECT_EQ(s.computed(), 1u);
    EXPECT_EQ(s.misses(), 1u);
    EXPECT_EQ(s.hits(), 1u);
    EXPECT_EQ(s.bytes_served(), 2 * before.size());
}

TEST(ServerCache, ListInspectVerifyEvict) {
    TempDir dir;
    InProcessServer server(dir.path() / "cache.db");
    auto stub = server.stub();
    const scene::Scene a = load_scene_json(mirror_scene_json("plane_low.obj", 32, 1e-2));
    const scene::Scene b = load_scene_json(mirror_scene_json("ball80.obj", 16, 1e-2));
    obtain_table(*stub, a, Chain::R);
    obtain_table(*stub, b, Chain::R);
    const std::string key_a = service::key_bytes(
        bounds::table_key(a, bounds::TableSpec{Chain::R, 0, 0}, bounds::bound_params_of(a)));

    v1::ListTablesRequest list_req;
    v1::ListTablesResponse list;
    auto ctx = context();
    ASSERT_TRUE(stub->ListTables(ctx.get(), list_req, &list).ok());
    EXPECT_EQ(list.tables_size(), 2);
    list_req.set_mesh_hash(service::mesh_hash_bytes(scene::hash_mesh(a.meshes[0])));
    list.Clear();
    ctx = context();
    ASSERT_TRUE(stub->ListTables(ctx.get(), list_req, &list).ok());
    ASSERT_EQ(list.tables_size(), 1);
    EXPECT_EQ(list.tables(0).table_key(), key_a);

    // Inspect: the per-row counts add up to the entry count of the local table.
    const table::Table local = local_table(a, Chain::R);
    v1::InspectTableRequest inspect_req;
    inspect_req.set_table_key(key_a);
    v1::InspectTableResponse inspect;
    ctx = context();
    ASSERT_TRUE(stub->InspectTable(ctx.get(), inspect_req, &inspect).ok());
    std::uint64_t sum = 0;
    for (auto n : inspect.entries_per_row())
        sum += n;
    EXPECT_EQ(inspect.entries_per_row_size(), 32);
    EXPECT_EQ(sum, local.entry_count());
    EXPECT_EQ(inspect.info().entry_count(), local.entry_count());
    EXPECT_EQ(inspect.max_entries_per_cell(), local.max_entries_per_cell());
    ASSERT_EQ(inspect.object_ids_size(), 1);
    EXPECT_EQ(inspect.object_ids(0), 0u);
    EXPECT_NE(inspect.spec_json().find("\"chain\":\"R\""), std::string::npos);

    v1::VerifyTableRequest verify_req;
    v1::VerifyTableResponse verify;
    ctx = context();
    ASSERT_TRUE(stub->VerifyTable(ctx.get(), verify_req, &verify).ok());
    EXPECT_EQ(verify.checked(), 2u);
    EXPECT_EQ(verify.failed(), 0u);

    // Evict a by key: dry run changes nothing, the real one removes it.
    v1::EvictTablesRequest evict_req;
    evict_req.add_table_keys(key_a);
    evict_req.set_dry_run(true);
    v1::EvictTablesResponse evict;
    ctx = context();
    ASSERT_TRUE(stub->EvictTables(ctx.get(), evict_req, &evict).ok());
    EXPECT_EQ(evict.evicted_keys_size(), 1);
    EXPECT_GT(evict.bytes_freed(), 0u);
    EXPECT_EQ(stats(*stub).tables(), 2u);
    evict_req.set_dry_run(false);
    evict.Clear();
    ctx = context();
    ASSERT_TRUE(stub->EvictTables(ctx.get(), evict_req, &evict).ok());
    EXPECT_EQ(evict.evicted_keys_size(), 1);
    EXPECT_EQ(stats(*stub).tables(), 1u);
    v1::GetTableInfoRequest info_req;
    info_req.set_table_key(key_a);
    v1::TableInfo info;
    ctx = context();
    ASSERT_TRUE(stub->GetTableInfo(ctx.get(), info_req, &info).ok());
    EXPECT_EQ(info.state(), v1::TABLE_STATE_ABSENT);
    std::vector<std::uint8_t> bytes;
    EXPECT_EQ(fetch(*stub, key_a, &bytes).error_code(), grpc::StatusCode::NOT_FOUND);
    // Requested again: a miss and a new computation.
    obtain_table(*stub, a, Chain::R);
    const v1::GetStatsResponse s = stats(*stub);
    EXPECT_EQ(s.computed(), 3u);
    EXPECT_EQ(s.misses(), 3u);
}

TEST(ServerCache, StreamResumesFromABand) {
    TempDir dir;
    InProcessServer server(dir.path() / "cache.db");
    auto stub = server.stub();
    // res 512 makes the CSR offsets alone 2 MiB: a table of several bands.
    const scene::Scene sc = load_scene_json(mirror_scene_json("plane_low.obj", 512, 1e-2));
    const std::vector<std::uint8_t> whole = obtain_table(*stub, sc, Chain::R);
    const std::string key = service::key_bytes(
        bounds::table_key(sc, bounds::TableSpec{Chain::R, 0, 0}, bounds::bound_params_of(sc)));
    const std::uint32_t bands = service::band_count(whole.size());
    ASSERT_GE(bands, 3u);
    std::vector<std::uint8_t> tail;
    std::vector<v1::TableBand> headers;
    ASSERT_TRUE(fetch(*stub, key, &tail, 2, &headers).ok());
    ASSERT_EQ(headers.size(), bands - 2);
    for (std::size_t k = 0; k < headers.size(); ++k) {
        EXPECT_EQ(headers[k].band_index(), 2 + k);
        EXPECT_EQ(headers[k].offset(), (2 + k) * std::uint64_t{service::k_band_bytes});
        EXPECT_EQ(headers[k].total_bytes(), whole.size());
    }
    std::vector<std::uint8_t> resumed;
    ASSERT_TRUE(fetch(*stub, key, &resumed, 0).ok());
    resumed.resize(2 * std::size_t{service::k_band_bytes});  // "bands 0, 1 arrived"
    resumed.insert(resumed.end(), tail.begin(), tail.end());
    EXPECT_EQ(resumed, whole);
    std::vector<std::uint8_t> none;
    EXPECT_EQ(fetch(*stub, key, &none, bands).error_code(), grpc::StatusCode::OUT_OF_RANGE);
}

}  // namespace
}  // namespace caustics::testing

// SPDX-License-Identifier: Apache-2.0
// The worker's cache flow against a real service: the server library (store, scheduler,
// gRPC handlers) on a real SQLite file in a temp dir, listening on an ephemeral 127.0.0.1
// port, reached by CacheClient over TCP — no mocks. Counters are the server's own
// (GetStats) and the client's.
#include <gtest/gtest.h>

#include <thread>

#include "client/net/cache_client.h"
#include "client/net/embedded.h"
#include "client/net/table_fetch.h"
#include "client/net/table_spec.h"
#include "common/bounds/table_compute.h"
#include "common/table/table_io.h"
#include "tests/integration/worker_drop_proxy.h"
#include "tests/integration/worker_test_env.h"

namespace caustics::net {
namespace {

using testing::TempDir;
using testing::load_scene_text;
using testing::mirror_scene;

class WorkerCache : public ::testing::Test {
  protected:
    void SetUp() override {
        EmbeddedOptions options;
        options.db_path = m_dir.path() / "cache.db";
        options.listen = "127.0.0.1:0";
        options.threads = 2;
        auto started = EmbeddedService::start(options);
        ASSERT_TRUE(started.has_value()) << started.error().message;
        m_server = std::move(*started);
        ASSERT_GT(m_server->port(), 0);
    }

    std::string address() const { return "127.0.0.1:" + std::to_string(m_server->port()); }

    std::unique_ptr<CacheClient> remote(ClientOptions options = {}) {
        auto client = CacheClient::connect(address(), options);
        EXPECT_TRUE(client->wait_connected().has_value());
        return client;
    }

    ServerStats stats() {
        auto client = remote();
        auto s = client->server_stats();
        EXPECT_TRUE(s.has_value()) << s.error().message;
        return s.value_or(ServerStats{});
    }

    static FetchOptions quiet() {
        FetchOptions options;
        options.progress = false;
        return options;
    }

    TempDir m_dir;
    std::unique_ptr<EmbeddedService> m_server;
};

TEST_F(WorkerCache, FirstFetchComputesSecondRenderIsAHit) {
    const scene::Scene first = load_scene_text(mirror_scene(64, 2, 2));
    const SceneRequests requests = scene_requests(first);
    ASSERT_EQ(requests.tables.size(), 2u);  // R for each light, both mirrors in each
    auto client = remote();
    FetchReport report;
    auto tables = fetch_scene_tables(*client, requests, quiet(), &report);
    ASSERT_TRUE(tables.has_value()) << tables.error().message;
    ASSERT_EQ(tables->size(), 2u);
    EXPECT_EQ(report.hits, 0u);
    EXPECT_EQ(report.computed, 2u);
    EXPECT_EQ(report.meshes_uploaded, 2u);
    ServerStats s = stats();
    EXPECT_EQ(s.misses, 2u);
    EXPECT_EQ(s.computed, 2u);
    EXPECT_EQ(s.hits, 0u);
    EXPECT_EQ(s.tables, 2u);
    EXPECT_EQ(s.meshes, 2u);

    // Re-render: another camera, image size and spp give the same tables — nothing is
    // computed or uploaded, both requests are hits (a new worker, a new connection).
    std::string text = mirror_scene(64, 2, 2);
    testing::replace_first(text, "\"eye\": [0, 0, -4]", "\"eye\": [2, 1, -6]");
    text.insert(text.rfind('}'), R"(, "render": {"spp": 128, "gamma": 20, "seed": 9})");
    const scene::Scene second = load_scene_text(text);
    ASSERT_NE(first.camera.eye, second.camera.eye);
    auto other = remote();
    FetchReport again;
    auto tables2 = fetch_scene_tables(*other, scene_requests(second), quiet(), &again);
    ASSERT_TRUE(tables2.has_value()) << tables2.error().message;
    EXPECT_EQ(again.hits, 2u);
    EXPECT_EQ(again.computed, 0u);
    EXPECT_EQ(again.meshes_checked, 0u);
    EXPECT_EQ(again.meshes_uploaded, 0u);
    s = stats();
    EXPECT_EQ(s.hits, 2u);
    EXPECT_EQ(s.misses, 2u);
    EXPECT_EQ(s.computed, 2u);
    for (std::size_t k = 0; k < 2; ++k)
        EXPECT_EQ(table::serialize((*tables)[k]), table::serialize((*tables2)[k]));
}

TEST_F(WorkerCache, FetchedTablesEqualInProcessComputationBitForBit) {
    // Two mirrors and two lights (R), then a mirror and a glass ball (R and T).
    for (const std::string& text : {mirror_scene(64, 2, 2), testing::mirror_and_glass_scene()}) {
        const scene::Scene sc = load_scene_text(text);
        const SceneRequests requests = scene_requests(sc);
        ASSERT_EQ(requests.tables.size(), 2u);
        auto client = remote();
        auto tables = fetch_scene_tables(*client, requests, quiet(), nullptr);
        ASSERT_TRUE(tables.has_value()) << tables.error().message;
        bounds::ComputeOptions options;
        options.threads = 1;  // another thread count than the server's: the same table
        options.progress = false;
        for (std::size_t k = 0; k < requests.tables.size(); ++k) {
            const table::Table local = bounds::compute_table(
                sc, bounds::spec_of(requests.tables[k]), bounds::bound_params_of(sc), options, nullptr);
            EXPECT_GT(local.entry_count(), 0u);
            EXPECT_EQ(table::serialize((*tables)[k]), table::serialize(local))
                << scene::chain_name(requests.tables[k].chain) << " table " << k;
        }
    }
    EXPECT_EQ(stats().computed, 4u);
}

TEST_F(WorkerCache, UploadsOnlyTheMeshesTheServerLacks) {
    // First a scene with one mirror: its mesh goes up.
    auto client = remote();
    FetchReport one;
    ASSERT_TRUE(fetch_scene_tables(*client, scene_requests(load_scene_text(mirror_scene(64, 1, 1))),
                                   quiet(), &one)
                    .has_value());
    EXPECT_EQ(one.meshes_checked, 1u);
    EXPECT_EQ(one.meshes_uploaded, 1u);
    // Then two mirrors: a new table that needs both meshes, of which the server lacks
    // only the second.
    const scene::Scene both = load_scene_text(mirror_scene(64, 2, 1));
    FetchReport two;
    ASSERT_TRUE(fetch_scene_tables(*client, scene_requests(both), quiet(), &two).has_value());
    EXPECT_EQ(two.hits, 0u);
    EXPECT_EQ(two.computed, 1u);
    EXPECT_EQ(two.meshes_checked, 2u);
    EXPECT_EQ(two.meshes_uploaded, 1u);
    EXPECT_EQ(two.upload_bytes, scene::canonical_mesh_bytes(both.mesh_of(1)).size());
    EXPECT_EQ(client->stats().meshes_uploaded, 2u);
    EXPECT_EQ(stats().meshes, 2u);
    // Uploading a mesh the server has is idempotent: it says so and stores nothing.
    auto again = client->upload_mesh(scene::hash_mesh(both.mesh_of(1)), both.mesh_of(1));
    ASSERT_TRUE(again.has_value()) << again.error().message;
    EXPECT_TRUE(*again);
    EXPECT_EQ(stats().meshes, 2u);
}

TEST_F(WorkerCache, TwoWorkersAtOnceShareOneJobPerTable) {
    const scene::Scene sc = load_scene_text(mirror_scene(64, 2, 2));
    const SceneRequests requests = scene_requests(sc);
    Result<std::vector<table::Table>> results[2];
    std::thread workers[2];
    for (int w = 0; w < 2; ++w)
        workers[w] = std::thread([&, w] {
            auto client = CacheClient::connect(address());
            results[w] = fetch_scene_tables(*client, requests, quiet(), nullptr);
        });
    for (std::thread& t : workers)
        t.join();
    for (const auto& r : results)
        ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_EQ(stats().computed, 2u);
    for (std::size_t k = 0; k < 2; ++k)
        EXPECT_EQ(table::serialize((*results[0])[k]), table::serialize((*results[1])[k]));
}

TEST_F(WorkerCache, ResumesAtTheNextBandAfterADroppedConnection) {
    // res 512: the 8-byte cell offsets alone are 2 MiB, so the table spans >= 3 bands.
    const scene::Scene sc = load_scene_text(mirror_scene(512, 1, 1));
    const SceneRequests requests = scene_requests(sc);
    auto direct = remote();
    auto tables = fetch_scene_tables(*direct, requests, quiet(), nullptr);
    ASSERT_TRUE(tables.has_value()) << tables.error().message;
    const auto expected = table::serialize(tables->front());
    ASSERT_GT(expected.size(), 2u << 20);

    // A relay that cuts the first connection 1.5 MiB into the server's bytes: band 0
    // (1 MiB) arrives, band 1 is cut in the middle.
    testing::DropProxy proxy(m_server->port(), 3u << 19);
    ClientOptions options;
    options.max_attempts = 4;
    auto client = CacheClient::connect("127.0.0.1:" + std::to_string(proxy.port()), options);
    auto fetched = client->fetch_table(requests.tables[0].key);
    ASSERT_TRUE(fetched.has_value()) << fetched.error().message;
    EXPECT_TRUE(proxy.cut());
    EXPECT_GE(proxy.connections(), 2);
    EXPECT_EQ(table::serialize(*fetched), expected);
    const ClientStats cs = client->stats();
    EXPECT_EQ(cs.stream_resumes, 1u);
    EXPECT_EQ(cs.last_resume_band, 1u);
    EXPECT_GE(cs.server_error, 1u);
    EXPECT_EQ(cs.table_bytes, expected.size());  // nothing fetched twice
    EXPECT_FALSE(client->failed());
}

TEST_F(WorkerCache, KeyMismatchIsRejectedAndCountsNothing) {
    const scene::Scene sc = load_scene_text(mirror_scene(64, 1, 1));
    SceneRequests requests = scene_requests(sc);
    auto client = remote();
    for (const MeshToSend& m : requests.meshes)
        ASSERT_TRUE(client->upload_mesh(m.hash, *m.mesh).has_value());
    requests.tables[0].key[0] ^= 0x5a;  // what a worker with another bounder version sends
    auto ticket = client->request_precompute(requests.tables[0]);
    ASSERT_FALSE(ticket.has_value());
    EXPECT_EQ(ticket.error().code, ErrorCode::invalid_argument);
    EXPECT_NE(ticket.error().message.find("INVALID_ARGUMENT"), std::string::npos)
        << ticket.error().message;
    EXPECT_FALSE(client->failed());  // an answer, not a server failure
    const ServerStats s = stats();
    EXPECT_EQ(s.misses + s.hits + s.computed, 0u);
}

TEST_F(WorkerCache, UnknownTableIsNotFound) {
    auto client = remote();
    table::TableKey key{};
    key[3] = 7;
    auto info = client->table_info(key);
    ASSERT_TRUE(info.has_value()) << info.error().message;
    EXPECT_EQ(info->state, RemoteTableState::absent);
    auto fetched = client->fetch_table(key);
    ASSERT_FALSE(fetched.has_value());
    EXPECT_EQ(fetched.error().code, ErrorCode::not_found);
    EXPECT_FALSE(client->failed());
}

TEST(WorkerCacheFailures, RefusedConnectionMarksTheServerFailed) {
    const int port = testing::closed_port();
    ClientOptions options;
    options.connect_timeout = std::chrono::milliseconds(300);
    options.retry_backoff = std::chrono::milliseconds(10);
    auto client = CacheClient::connect("127.0.0.1:" + std::to_string(port), options);
    auto connected = client->wait_connected();
    ASSERT_FALSE(connected.has_value());
    EXPECT_EQ(connected.error().code, ErrorCode::io_error);
    EXPECT_NE(connected.error().message.find("cannot connect to server 127.0.0.1:"),
              std::string::npos)
        << connected.error().message;
    EXPECT_TRUE(client->failed());
    // Later calls fail at once, without network traffic.
    auto info = client->table_info(table::TableKey{});
    ASSERT_FALSE(info.has_value());
    EXPECT_NE(info.error().message.find("marked failed"), std::string::npos);
    EXPECT_EQ(client->stats().server_error, 1u);
}

TEST(WorkerCacheFailures, RetriesThenFailsOnAServerThatIsDown) {
    const int port = testing::closed_port();
    ClientOptions options;
    options.max_attempts = 3;
    options.connect_timeout = std::chrono::milliseconds(200);
    options.retry_backoff = std::chrono::milliseconds(10);
    auto client = CacheClient::connect("127.0.0.1:" + std::to_string(port), options);
    auto info = client->table_info(table::TableKey{});  // no wait_connected first
    ASSERT_FALSE(info.has_value());
    EXPECT_EQ(info.error().code, ErrorCode::io_error);
    EXPECT_NE(info.error().message.find("UNAVAILABLE"), std::string::npos)
        << info.error().message;
    EXPECT_NE(info.error().message.find("after 3 attempts"), std::string::npos);
    const ClientStats cs = client->stats();
    EXPECT_EQ(cs.server_error, 3u);
    EXPECT_EQ(cs.retries, 2u);
    EXPECT_TRUE(client->failed());
}

TEST(WorkerCacheFailures, ASilentServerTimesOut) {
    testing::SilentListener silent;  // accepts TCP connections, never answers
    ClientOptions options;
    options.call_timeout = std::chrono::milliseconds(300);
    options.connect_timeout = std::chrono::milliseconds(300);
    options.max_attempts = 2;
    options.retry_backoff = std::chrono::milliseconds(10);
    auto client =
        CacheClient::connect("127.0.0.1:" + std::to_string(silent.port()), options);
    auto info = client->table_info(table::TableKey{});
    ASSERT_FALSE(info.has_value());
    EXPECT_EQ(info.error().code, ErrorCode::io_error);
    EXPECT_NE(info.error().message.find("DEADLINE_EXCEEDED"), std::string::npos)
        << info.error().message;
    EXPECT_EQ(client->stats().server_timeout, 2u);
    EXPECT_TRUE(client->failed());
}

TEST(WorkerEmbedded, InProcessRoundTripSurvivesARestart) {
    TempDir dir;
    EmbeddedOptions options;
    options.db_path = dir.path() / "sub" / "folder" / "cache.db";  // folders are created
    options.threads = 2;
    const scene::Scene sc = load_scene_text(mirror_scene(64, 2, 2));
    const SceneRequests requests = scene_requests(sc);
    std::vector<std::uint8_t> first_bytes;
    {
        auto service = EmbeddedService::start(options);
        ASSERT_TRUE(service.has_value()) << service.error().message;
        EXPECT_EQ((*service)->port(), 0);  // no listener
        auto client = (*service)->client();
        ASSERT_TRUE(client->wait_connected().has_value());
        FetchOptions fo;
        fo.progress = false;
        FetchReport report;
        auto tables = fetch_scene_tables(*client, requests, fo, &report);
        ASSERT_TRUE(tables.has_value()) << tables.error().message;
        EXPECT_EQ(report.computed, 2u);
        first_bytes = table::serialize(tables->back());
    }
    ASSERT_TRUE(std::filesystem::exists(options.db_path));
    auto service = EmbeddedService::start(options);
    ASSERT_TRUE(service.has_value()) << service.error().message;
    auto client = (*service)->client();
    FetchOptions fo;
    fo.progress = false;
    FetchReport report;
    auto tables = fetch_scene_tables(*client, requests, fo, &report);
    ASSERT_TRUE(tables.has_value()) << tables.error().message;
    EXPECT_EQ(report.hits, 2u);
    EXPECT_EQ(report.computed, 0u);
    EXPECT_EQ(table::serialize(tables->back()), first_bytes);
    auto s = client->server_stats();
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->computed, 2u);  // counters persist across restarts
    EXPECT_EQ(s->hits, 2u);
}

}  // namespace
}  // namespace caustics::net

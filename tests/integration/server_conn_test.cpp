// SPDX-License-Identifier: Apache-2.0
// caustics-server's connection and liveness rules (issue 14.11): an idle client
// connection is closed (GRPC_ARG_MAX_CONNECTION_IDLE_MS), a second server cannot bind a
// port in use (no SO_REUSEPORT), and a running job emits heartbeat lines.
#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <string>
#include <vector>

#include "tests/integration/server_harness.h"

namespace caustics::testing {
namespace {

using scene::Chain;

TEST(ServerConnections, AnIdleConnectionIsClosedAndTheClientReconnects) {
    TempDir dir;
    service::HostOptions host;
    host.listen = "127.0.0.1:0";
    host.max_idle_ms = 300;
    InProcessServer server(dir.path() / "cache.db", {}, host);
    auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(server.port()),
                                       grpc::InsecureChannelCredentials());
    auto stub = v1::CacheService::NewStub(channel);
    stats(*stub);  // one call: the connection is up
    ASSERT_EQ(channel->GetState(false), GRPC_CHANNEL_READY);
    // The server closes it once idle (GOAWAY): the channel leaves READY. The deadline only
    // bounds a broken run; the close comes after about 300 ms.
    const bool changed = channel->WaitForStateChange(
        GRPC_CHANNEL_READY, std::chrono::system_clock::now() + std::chrono::seconds(60));
    ASSERT_TRUE(changed) << "the server never closed an idle connection";
    EXPECT_NE(channel->GetState(false), GRPC_CHANNEL_READY);
    stats(*stub);  // the next call reconnects
}

TEST(ServerConnections, ASecondServerCannotBindAPortInUse) {
    TempDir dir;
    InProcessServer first(dir.path() / "a.db");
    auto store = store::SqliteStore::open(dir.path() / "b.db", {});
    ASSERT_TRUE(store.has_value()) << store.error().message;
    service::CacheCore core(**store, {});
    service::HostOptions host;
    host.listen = "127.0.0.1:" + std::to_string(first.port());
    auto second = service::ServiceHost::start(core, host);
    ASSERT_FALSE(second.has_value()) << "two servers listen on port " << first.port();
    EXPECT_NE(second.error().message.find("address in use"), std::string::npos)
        << second.error().message;
}

TEST(ServerConnections, ARunningJobSendsHeartbeatLines) {
    TempDir dir;
    service::CoreOptions core;
    core.scheduler.threads = 1;
    std::mutex mutex;
    std::vector<std::string> lines;
    core.scheduler.heartbeat_interval = std::chrono::milliseconds(0);  // every tick
    core.scheduler.heartbeat = [&](const std::string& line) {
        std::lock_guard<std::mutex> lock(mutex);
        lines.push_back(line);
    };
    InProcessServer server(dir.path() / "cache.db", core);
    auto stub = server.stub();
    const scene::Scene sc = load_scene_json(mirror_scene_json("plane1k.obj", 16, 1e-2));
    ASSERT_EQ(upload_missing(*stub, sc, Chain::R), 1);
    v1::RequestPrecomputeResponse resp;
    ASSERT_TRUE(request(*stub, spec_of(sc, Chain::R), &resp).ok());
    const auto progress = watch(*stub, resp.table_key());
    ASSERT_FALSE(progress.empty());
    EXPECT_EQ(progress.back().state(), v1::JOB_STATE_SUCCEEDED);
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_FALSE(lines.empty());
    EXPECT_NE(lines.front().find("job 1 table "), std::string::npos) << lines.front();
    EXPECT_NE(lines.front().find(" triangles), "), std::string::npos) << lines.front();
}

}  // namespace
}  // namespace caustics::testing

// SPDX-License-Identifier: Apache-2.0
// Load: 32 concurrent clients (one channel each) stream the same table from one server
// over loopback. All complete with identical, valid bytes; the counters add up. Prints
// the loopback fetch throughput (no time limit is asserted).
#include <gtest/gtest.h>

#include <barrier>
#include <chrono>
#include <thread>

#include "common/table/table_io.h"
#include "server/service/convert.h"
#include "tests/integration/server_harness.h"

namespace caustics::testing {
namespace {

using scene::Chain;

// 32 first connections at once in a fresh process (each ctest test is one), as 32 workers
// starting together: every call succeeds. This is the condition under which gRPC 1.51 read
// a clobbered errno after connect() (see client/net/grpc_channel.h).
TEST(ServerLoad, ThirtyTwoFirstConnectionsAtOnce) {
    TempDir dir;
    InProcessServer server(dir.path() / "cache.db");
    constexpr int k_clients = 32;
    std::vector<grpc::Status> status(k_clients);
    std::barrier start(k_clients);
    std::vector<std::thread> clients;
    for (int c = 0; c < k_clients; ++c)
        clients.emplace_back([&, c] {
            auto stub = server.stub();
            start.arrive_and_wait();
            v1::GetStatsResponse resp;
            auto ctx = context();
            status[c] = stub->GetStats(ctx.get(), v1::GetStatsRequest(), &resp);
        });
    for (auto& t : clients)
        t.join();
    for (int c = 0; c < k_clients; ++c)
        EXPECT_TRUE(status[c].ok()) << c << ": " << status[c].error_message();
}

TEST(ServerLoad, ThirtyTwoClientsFetchOneTable) {
    TempDir dir;
    InProcessServer server(dir.path() / "cache.db");
    const scene::Scene sc = load_scene_json(mirror_scene_json("plane1k.obj", 256, 1e-2));
    const std::vector<std::uint8_t> reference = obtain_table(*server.stub(), sc, Chain::R);
    const auto decoded = table::deserialize(reference);
    ASSERT_TRUE(decoded.has_value()) << decoded.error().message;
    const std::string key = service::key_bytes(decoded->header().key);
    // One client alone first (the payload is in the server's cache after obtain_table).
    {
        auto stub = server.stub();
        std::vector<std::uint8_t> one;
        const auto t0 = std::chrono::steady_clock::now();
        ASSERT_TRUE(fetch(*stub, key, &one).ok());
        const double s1 =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        EXPECT_EQ(one, reference);
        std::printf("load: 1 client x %.2f MiB: %.3f s, %.1f MiB/s\n",
                    static_cast<double>(reference.size()) / (1 << 20), s1,
                    static_cast<double>(reference.size()) / (1 << 20) / s1);
    }
    const v1::GetStatsResponse before = stats(*server.stub());

    constexpr int k_clients = 32;
    std::vector<std::vector<std::uint8_t>> got(k_clients);
    std::vector<grpc::Status> status(k_clients);
    std::vector<double> seconds(k_clients);
    std::barrier start(k_clients + 1);
    std::vector<std::thread> clients;
    for (int c = 0; c < k_clients; ++c)
        clients.emplace_back([&, c] {
            auto stub = server.stub();
            start.arrive_and_wait();
            const auto t0 = std::chrono::steady_clock::now();
            status[c] = fetch(*stub, key, &got[c]);
            seconds[c] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
                             .count();
        });
    start.arrive_and_wait();
    const auto t0 = std::chrono::steady_clock::now();
    for (auto& t : clients)
        t.join();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (int c = 0; c < k_clients; ++c) {
        ASSERT_TRUE(status[c].ok()) << c << ": " << status[c].error_message();
        EXPECT_EQ(got[c], reference) << c;
    }
    const v1::GetStatsResponse after = stats(*server.stub());
    EXPECT_EQ(after.bytes_served() - before.bytes_served(), k_clients * reference.size());
    EXPECT_EQ(after.computed(), 1u);
    const double mb = static_cast<double>(reference.size()) * k_clients / (1 << 20);
    const double slowest = *std::max_element(seconds.begin(), seconds.end());
    std::printf("load: %d clients x %.2f MiB (%llu entries, %u bands): %.3f s wall, slowest "
                "client %.3f s, %.1f MiB/s, %.3g entries/s, %.2f bytes/entry\n",
                k_clients, static_cast<double>(reference.size()) / (1 << 20),
                static_cast<unsigned long long>(decoded->entry_count()),
                service::band_count(reference.size()), wall, slowest, mb / wall,
                static_cast<double>(decoded->entry_count()) * k_clients / wall,
                static_cast<double>(reference.size()) /
                    static_cast<double>(std::max<std::uint64_t>(1, decoded->entry_count())));
}

}  // namespace
}  // namespace caustics::testing

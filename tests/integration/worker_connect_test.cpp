// SPDX-License-Identifier: Apache-2.0
// The worker's connection to a server that is not there yet: a failed first connection
// attempt (refused: the server still starting, or gRPC 1.51's spurious "connect: No such
// file or directory", client/net/grpc_channel.h) is survived within connect_retry, and a
// server that stays away still fails fast with a clear message. Real sockets, a real
// service on 127.0.0.1.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "client/net/cache_client.h"
#include "client/net/embedded.h"
#include "client/net/grpc_channel.h"
#include "client/net/table_fetch.h"
#include "client/net/table_spec.h"
#include "common/table/table_io.h"
#include "tests/integration/worker_drop_proxy.h"
#include "tests/integration/worker_test_env.h"

namespace caustics::net {
namespace {

// A 127.0.0.1 port held bound but not listening (connections to it are refused, and no
// other process gets it) until release().
class RefusingPort {
  public:
    RefusingPort() {
        m_fd = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in addr{};
        addr.sin_family = AF_INET;
        addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t len = sizeof(addr);
        EXPECT_EQ(::bind(m_fd, reinterpret_cast<sockaddr*>(&addr), len), 0);
        EXPECT_EQ(::getsockname(m_fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
        m_port = ntohs(addr.sin_port);
    }
    ~RefusingPort() { release(); }
    void release() {
        if (m_fd >= 0)
            ::close(m_fd);
        m_fd = -1;
    }
    int port() const { return m_port; }

  private:
    int m_fd = -1;
    int m_port = 0;
};

// Waits (hang guard 60 s) until `channel` reports a failed connection attempt.
bool saw_failed_attempt(grpc::Channel& channel) {
    const auto until = std::chrono::system_clock::now() + std::chrono::seconds(60);
    grpc_connectivity_state state = channel.GetState(false);
    while (state != GRPC_CHANNEL_TRANSIENT_FAILURE) {
        if (!channel.WaitForStateChange(state, until))
            return false;
        state = channel.GetState(false);
    }
    return true;
}

TEST(WorkerConnect, SurvivesAFailedFirstAttempt) {
    testing::TempDir dir;
    RefusingPort port;
    const std::string target = "127.0.0.1:" + std::to_string(port.port());
    auto channel = insecure_channel(target, grpc::ChannelArguments());
    ClientOptions options;
    options.connect_timeout = std::chrono::seconds(60);  // hang guards, not expectations
    options.connect_retry = std::chrono::seconds(30);
    CacheClient client(channel, target, options);
    Result<void> connected;
    std::thread worker([&] { connected = client.wait_connected(); });
    // The first attempt is refused; only then does the server start on that port.
    ASSERT_TRUE(saw_failed_attempt(*channel));
    port.release();
    EmbeddedOptions eo;
    eo.db_path = dir.path() / "cache.db";
    eo.listen = target;
    eo.threads = 1;
    auto server = EmbeddedService::start(eo);
    worker.join();
    ASSERT_TRUE(server.has_value()) << server.error().message;
    ASSERT_TRUE(connected.has_value()) << connected.error().message;
    EXPECT_FALSE(client.failed());
    auto stats = client.server_stats();
    ASSERT_TRUE(stats.has_value()) << stats.error().message;
    EXPECT_EQ(client.stats().server_error, 0u);
}

TEST(WorkerConnect, ADeadServerStillFailsWithinTheRetryWindow) {
    RefusingPort port;  // refused for the whole test
    ClientOptions options;
    options.connect_timeout = std::chrono::seconds(60);  // not reached: connect_retry is
    options.connect_retry = std::chrono::milliseconds(300);
    auto client = CacheClient::connect("127.0.0.1:" + std::to_string(port.port()), options);
    auto connected = client->wait_connected();
    ASSERT_FALSE(connected.has_value());
    EXPECT_EQ(connected.error().code, ErrorCode::io_error);
    EXPECT_NE(connected.error().message.find("the connection failed"), std::string::npos)
        << connected.error().message;
    EXPECT_TRUE(client->failed());
}

// Found by server_soak_test (a server killed between a table's last band and its
// status): every band arrived, so the table is complete (table_io checks its checksum);
// the client must not resume past the last band (OUT_OF_RANGE, the fetch failed).
TEST(WorkerConnect, AllBandsWithoutTheStatusAreAWholeTable) {
    testing::TempDir dir;
    EmbeddedOptions eo;
    eo.db_path = dir.path() / "cache.db";
    eo.listen = "127.0.0.1:0";
    eo.threads = 1;
    auto server = EmbeddedService::start(eo);
    ASSERT_TRUE(server.has_value()) << server.error().message;
    const scene::Scene sc = testing::load_scene_text(testing::mirror_scene(64, 1, 1));
    const SceneRequests requests = scene_requests(sc);
    auto direct = CacheClient::connect("127.0.0.1:" + std::to_string((*server)->port()));
    FetchOptions quiet;
    quiet.progress = false;
    auto tables = fetch_scene_tables(*direct, requests, quiet, nullptr);
    ASSERT_TRUE(tables.has_value()) << tables.error().message;
    // The first connection loses the call's trailers (its status), nothing else.
    testing::DropProxy proxy((*server)->port(), testing::DropProxy::k_before_trailers);
    auto client = CacheClient::connect("127.0.0.1:" + std::to_string(proxy.port()));
    auto fetched = client->fetch_table(requests.tables[0].key);
    EXPECT_TRUE(proxy.cut());
    ASSERT_TRUE(fetched.has_value()) << fetched.error().message;
    EXPECT_EQ(table::serialize(*fetched), table::serialize(tables->front()));
    EXPECT_EQ(client->stats().stream_resumes, 0u);
    EXPECT_FALSE(client->failed());
}

}  // namespace
}  // namespace caustics::net

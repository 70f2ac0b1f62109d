// SPDX-License-Identifier: Apache-2.0
// Soak (issue 14): 32 workers (threads running the worker's real acquisition flow:
// CacheClient::wait_connected, then net::fetch_scene_tables: HasMeshes, uploads,
// RequestPrecompute, WatchJob, StreamTable) fetch small tables from one caustics-server
// process on a loopback port while the tables are evicted every ~2 s and the server is
// restarted on the same port, alternately after SIGTERM and SIGKILL. Every fetched table
// must be byte-equal to the one computed in this process for its key (no wrong table);
// every failed fetch must end with a message (no hang: each call has a deadline, ctest's
// TIMEOUT guards the rest); afterwards every table is served correctly and the DB passes
// VerifyTable, the store's verify and SQLite's integrity_check.
// CAUSTICS_SOAK_SECONDS sets the duration (default 60; CI runs the default).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <atomic>
#include <cstdlib>
#include <deque>
#include <map>
#include <mutex>
#include <random>
#include <regex>
#include <thread>

#include "client/net/cache_client.h"
#include "client/net/table_fetch.h"
#include "client/net/table_spec.h"
#include "common/table/key_text.h"
#include "common/table/table_io.h"
#include "server/service/convert.h"
#include "tests/integration/server_harness.h"

namespace caustics::testing {
namespace {

using scene::Chain;

// One table the workers ask for, with the answer computed in this process.
struct Expected {
    scene::Scene scene;
    net::SceneRequests requests;
    std::vector<std::uint8_t> bytes;  // table::serialize of compute_table
};

struct Tally {
    std::mutex mutex;
    std::uint64_t ok = 0;
    std::uint64_t wrong = 0;
    std::uint64_t failed = 0;
    std::map<std::string, int> failures;  // message with numbers blanked -> count
    std::vector<std::string> problems;    // wrong tables, unclear failures
};

void record_failure(Tally& tally, const std::string& message) {
    static const std::regex digits("[0-9]+");
    std::lock_guard lock(tally.mutex);
    ++tally.failed;
    ++tally.failures[std::regex_replace(message.substr(0, 160), digits, "N")];
    if (message.empty() || message.find("UNKNOWN") != std::string::npos)
        tally.problems.push_back("unclear failure: \"" + message + "\"");
}

// The worker loop: a new client per fetch (as a new caustics-render process would).
void worker(int id, const std::string& target, const std::deque<Expected>& tables,
            const std::atomic<bool>& stop, Tally& tally) {
    std::mt19937 rng(static_cast<unsigned>(id));
    net::ClientOptions options;
    options.connect_timeout = std::chrono::seconds(10);
    options.call_timeout = std::chrono::seconds(10);
    options.stream_timeout = std::chrono::seconds(30);
    options.watch_timeout = std::chrono::seconds(60);
    options.max_attempts = 4;
    options.retry_backoff = std::chrono::milliseconds(100);
    net::FetchOptions quiet;
    quiet.progress = false;
    while (!stop) {
        const Expected& e = tables[rng() % tables.size()];
        auto client = net::CacheClient::connect(target, options);
        if (auto c = client->wait_connected(); !c) {
            record_failure(tally, c.error().message);
        } else if (auto got = net::fetch_scene_tables(*client, e.requests, quiet, nullptr);
                   !got) {
            record_failure(tally, got.error().message);
        } else {
            const bool same = got->size() == 1 && table::serialize(got->front()) == e.bytes;
            std::lock_guard lock(tally.mutex);
            ++(same ? tally.ok : tally.wrong);
            if (!same)
                tally.problems.push_back("worker " + std::to_string(id) +
                                         ": a wrong table for key " +
                                         table::key_to_hex(e.requests.tables[0].key));
        }
        // A pause between fetches keeps 32 workers from saturating a 2-core CI machine.
        std::this_thread::sleep_for(std::chrono::milliseconds(50 + rng() % 200));
    }
}

grpc::Status evict_all(Stub& stub, const std::deque<Expected>& tables) {
    v1::EvictTablesRequest req;
    for (const Expected& e : tables)
        req.add_table_keys(service::key_bytes(e.requests.tables[0].key));
    v1::EvictTablesResponse resp;
    auto ctx = context(10.0);
    return stub.EvictTables(ctx.get(), req, &resp);
}

TEST(ServerSoak, WorkersSurviveEvictionsAndRestarts) {
    const char* env = std::getenv("CAUSTICS_SOAK_SECONDS");
    const int seconds = env && *env ? std::atoi(env) : 60;
    TempDir dir;
    const auto db = dir.path() / "cache.db";
    const std::vector<std::string> args = {"--threads", "1", "--max-jobs", "2", "--grace", "2"};
    auto server = std::make_unique<ChildServer>(dir.path(), db, args);
    const int port = server->port();
    const std::string target = "127.0.0.1:" + std::to_string(port);

    // Four small tables (29 triangles, res 12 to 24: ~0.1 s each on one core).
    std::deque<Expected> tables;
    for (int res : {12, 16, 20, 24}) {
        Expected& e = tables.emplace_back();
        e.scene = load_scene_json(mirror_scene_json("plane_low.obj", res, 1e-2));
        e.requests = net::scene_requests(e.scene);
        ASSERT_EQ(e.requests.tables.size(), 1u);
        e.bytes = table::serialize(local_table(e.scene, Chain::R));
    }

    std::atomic<bool> stop{false};
    Tally tally;
    std::vector<std::thread> workers;
    for (int w = 0; w < 32; ++w)
        workers.emplace_back(worker, w, target, std::cref(tables), std::cref(stop),
                             std::ref(tally));
    int restarts = 0;
    int evictions = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    for (int round = 1; std::chrono::steady_clock::now() < end; ++round) {
        std::this_thread::sleep_for(std::chrono::seconds(2));
        if (round % 3 != 0) {
            const grpc::Status s = evict_all(*server->stub(), tables);
            EXPECT_TRUE(s.ok()) << s.error_message();
            evictions += s.ok();
            continue;
        }
        const bool kill = (round / 3) % 2 == 0;
        const int status = server->stop(kill ? SIGKILL : SIGTERM);
        if (kill)
            EXPECT_TRUE(WIFSIGNALED(status)) << status;
        else
            EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
                << "SIGTERM: status " << status << "\n" << server->log();
        server = std::make_unique<ChildServer>(dir.path(), db, args, port);
        ++restarts;
    }
    stop = true;
    for (auto& t : workers)
        t.join();

    std::printf("soak: %d s, %d restarts, %d evictions: %llu tables fetched, %llu failed "
                "fetches, %llu wrong\n",
                seconds, restarts, evictions, static_cast<unsigned long long>(tally.ok),
                static_cast<unsigned long long>(tally.failed),
                static_cast<unsigned long long>(tally.wrong));
    for (const auto& [message, n] : tally.failures)
        std::printf("soak: %5d x %s\n", n, message.c_str());
    for (const std::string& p : tally.problems)
        ADD_FAILURE() << p;
    EXPECT_EQ(tally.wrong, 0u);
    EXPECT_GE(tally.ok, tables.size());
    EXPECT_GE(restarts, seconds >= 12 ? 2 : 0);  // both kinds when there is time

    // Afterwards: every table served correctly, nothing corrupt, a sound file.
    auto stub = server->stub();
    for (const Expected& e : tables)
        EXPECT_TRUE(obtain_table(*stub, e.scene, Chain::R) == e.bytes);
    v1::VerifyTableResponse verified;
    auto ctx = context();
    ASSERT_TRUE(stub->VerifyTable(ctx.get(), v1::VerifyTableRequest(), &verified).ok());
    EXPECT_EQ(verified.failed(), 0u);
    const int status = server->stop(SIGTERM);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    store::OpenOptions read_only;
    read_only.read_only = true;
    auto st = store::SqliteStore::open(db, read_only);
    ASSERT_TRUE(st.has_value()) << st.error().message;
    const auto check = (*st)->integrity_check();
    ASSERT_TRUE(check.has_value()) << check.error().message;
    EXPECT_EQ(*check, "ok");
    const auto rows = (*st)->list_tables(std::nullopt);
    ASSERT_TRUE(rows.has_value());
    EXPECT_EQ(rows->size(), tables.size());
    for (const store::TableRecord& r : *rows) {
        const auto v = (*st)->verify_table(r.key);
        ASSERT_TRUE(v.has_value());
        EXPECT_EQ(v->status, store::VerifyStatus::ok) << store::key_to_hex(r.key);
    }
}

}  // namespace
}  // namespace caustics::testing

// SPDX-License-Identifier: Apache-2.0
// gRPC fuzz (issue 14): a seeded, bounded run of adversarial calls on every RPC
// (server_fuzz_cases.h) from three clients at once against the caustics-server binary on
// an ephemeral loopback port with a real SQLite file, then evictions during streams and
// during a job. Afterwards the server still serves a normal request with the reference
// bytes, its VerifyTable finds nothing wrong, it stops cleanly on SIGTERM, and the file
// passes the store's verify and SQLite's integrity_check.
// CAUSTICS_FUZZ_SEED and CAUSTICS_FUZZ_CASES override the seed and the case count;
// CAUSTICS_FUZZ_VERBOSE=1 prints every case and its answer.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <atomic>
#include <cstdlib>
#include <map>
#include <mutex>
#include <thread>

#include "client/net/grpc_channel.h"
#include "common/table/table_io.h"
#include "server/service/convert.h"
#include "tests/integration/server_fuzz_cases.h"

namespace caustics::testing {
namespace {

using scene::Chain;

std::uint64_t env_or(const char* name, std::uint64_t fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::strtoull(v, nullptr, 10) : fallback;
}

std::string key_of(const std::vector<std::uint8_t>& table_bytes) {
    const auto decoded = table::deserialize(table_bytes);
    EXPECT_TRUE(decoded.has_value());
    return decoded ? service::key_bytes(decoded->header().key) : std::string();
}

grpc::Status evict(Stub& stub, const std::string& key, v1::EvictTablesResponse* resp) {
    v1::EvictTablesRequest req;
    req.add_table_keys(key);
    auto ctx = context();
    return stub.EvictTables(ctx.get(), req, resp);
}

// Streams `key` slowly (a pause per band) while another client evicts it after the first
// band: the stream ends OK with exactly `reference`, or fails with a clear status.
void evict_during_stream(Stub& reader_stub, Stub& evict_stub, const std::string& key,
                         const std::vector<std::uint8_t>& reference) {
    std::atomic<bool> first_band{false};
    std::vector<std::uint8_t> got;
    grpc::Status streamed;
    std::thread reader([&] {
        v1::StreamTableRequest req;
        req.set_table_key(key);
        auto ctx = context();
        auto stream = reader_stub.StreamTable(ctx.get(), req);
        v1::TableBand band;
        while (stream->Read(&band)) {
            got.insert(got.end(), band.data().begin(), band.data().end());
            first_band = true;
            std::this_thread::sleep_for(std::chrono::milliseconds(30));
        }
        first_band = true;
        streamed = stream->Finish();
    });
    while (!first_band)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    v1::EvictTablesResponse evicted;
    const grpc::Status e = evict(evict_stub, key, &evicted);
    reader.join();
    EXPECT_TRUE(e.ok()) << e.error_message();
    EXPECT_EQ(evicted.evicted_keys_size() + evicted.skipped_keys_size(), 1);
    if (streamed.ok())
        EXPECT_TRUE(got == reference) << "a stream cut by an eviction delivered other bytes";
    else
        EXPECT_FALSE(streamed.error_message().empty());
}

TEST(ServerFuzz, AdversarialCallsLeaveTheServerServingAndTheDbSound) {
    const std::uint64_t seed = env_or("CAUSTICS_FUZZ_SEED", 14);
    const std::uint64_t cases = env_or("CAUSTICS_FUZZ_CASES", 450);
    const bool verbose = env_or("CAUSTICS_FUZZ_VERBOSE", 0) != 0;  // print every case
    std::printf("fuzz: seed %llu, %llu cases (CAUSTICS_FUZZ_SEED, CAUSTICS_FUZZ_CASES)\n",
                static_cast<unsigned long long>(seed), static_cast<unsigned long long>(cases));
    TempDir dir;
    const auto db = dir.path() / "cache.db";
    ChildServer server(dir.path(), db,
                       {"--threads", "1", "--max-message-bytes", "1M", "--max-mesh-bytes", "4M",
                        "--max-queued", "8", "--grace", "5"});
    auto stub = server.stub();
    const scene::Scene small = load_scene_json(mirror_scene_json("plane_low.obj", 16, 1e-2));
    FuzzWorld world;
    world.table = obtain_table(*stub, small, Chain::R);
    world.key = key_of(world.table);
    world.spec = spec_of(small, Chain::R);
    world.mesh_hash = world.spec.objects(0).mesh_hash();
    world.mesh = scene::canonical_mesh_bytes(small.meshes[0]);
    world.max_message_bytes = 1 << 20;
    ASSERT_EQ(world.table, table::serialize(local_table(small, Chain::R)));

    // Three clients, each its own channel and case sequence.
    std::mutex mutex;
    std::vector<FuzzVerdict> problems;
    std::map<std::string, int> seen;  // "RPC status" -> count, printed
    std::vector<std::thread> clients;
    for (std::uint64_t c = 0; c < 3; ++c)
        clients.emplace_back([&, c] {
            auto own = server.stub();
            grpc::GenericStub generic(net::insecure_channel(
                "127.0.0.1:" + std::to_string(server.port()), grpc::ChannelArguments()));
            FuzzRng rng(seed * 3 + c);
            for (std::uint64_t k = c; k < cases; k += 3) {
                FuzzVerdict v = run_fuzz_case(*own, generic, world, rng);
                std::lock_guard lock(mutex);
                if (verbose)
                    std::printf("case %llu: %s: %d %s\n", static_cast<unsigned long long>(k),
                                v.name.c_str(), v.status.error_code(),
                                v.status.error_message().substr(0, 200).c_str());
                ++seen[v.name.substr(0, v.name.find(' ', 4)) + " " +
                       std::to_string(v.status.error_code())];
                if (!v.problem.empty()) {
                    v.name = "case " + std::to_string(k) + ": " + v.name;
                    problems.push_back(std::move(v));
                }
            }
        });
    for (auto& t : clients)
        t.join();
    std::string summary;
    for (const auto& [what, n] : seen)
        summary += " " + what + ":" + std::to_string(n);
    std::printf("fuzz: (call status:count)%s\n", summary.c_str());
    for (const FuzzVerdict& v : problems)
        ADD_FAILURE() << v.name << ": " << v.problem << " (status " << v.status.error_code()
                      << ": " << v.status.error_message() << ")";
    if (!problems.empty()) {
        const std::string log = server.log();
        std::printf("server log (last 4000 bytes):\n%s\n",
                    log.substr(log.size() > 4000 ? log.size() - 4000 : 0).c_str());
    }

    // Evictions during a multi-band stream, and of a table whose job is still running.
    const scene::Scene large = load_scene_json(mirror_scene_json("plane1k.obj", 96, 1e-2));
    const std::vector<std::uint8_t> large_table = obtain_table(*stub, large, Chain::R);
    ASSERT_GE(service::band_count(large_table.size()), 2u);
    auto other = server.stub();
    for (int round = 0; round < 2; ++round) {
        evict_during_stream(*stub, *other, key_of(large_table), large_table);
        v1::RequestPrecomputeResponse job;
        ASSERT_TRUE(request(*stub, spec_of(large, Chain::R), &job).ok());
        v1::EvictTablesResponse evicted;
        ASSERT_TRUE(evict(*other, job.table_key(), &evicted).ok());
        EXPECT_TRUE(obtain_table(*stub, large, Chain::R) == large_table) << round;
    }

    // Still serving, correctly; nothing corrupt; a clean stop; a sound file.
    EXPECT_TRUE(obtain_table(*stub, small, Chain::R) == world.table);
    v1::VerifyTableResponse verified;
    auto ctx = context();
    ASSERT_TRUE(stub->VerifyTable(ctx.get(), v1::VerifyTableRequest(), &verified).ok());
    EXPECT_GE(verified.checked(), 2u);
    EXPECT_EQ(verified.failed(), 0u);
    const int status = server.stop(SIGTERM);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << "\n" << server.log();
    store::OpenOptions read_only;
    read_only.read_only = true;
    auto st = store::SqliteStore::open(db, read_only);
    ASSERT_TRUE(st.has_value()) << st.error().message;
    const auto check = (*st)->integrity_check();
    ASSERT_TRUE(check.has_value()) << check.error().message;
    EXPECT_EQ(*check, "ok");
    const auto tables = (*st)->list_tables(std::nullopt);
    ASSERT_TRUE(tables.has_value());
    for (const store::TableRecord& r : *tables) {
        const auto v = (*st)->verify_table(r.key);
        ASSERT_TRUE(v.has_value());
        EXPECT_EQ(v->status, store::VerifyStatus::ok) << store::key_to_hex(r.key);
    }
}

}  // namespace
}  // namespace caustics::testing

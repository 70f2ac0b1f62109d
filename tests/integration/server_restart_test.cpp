// SPDX-License-Identifier: Apache-2.0
// caustics-server as a child process: kill -9 during a precompute, SIGTERM with a job
// left unfinished, clean SIGTERM; and a stored blob corrupted on disk. After each, the
// store is consistent, the job restarts, and the served table equals compute_table in
// this process byte for byte.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <fstream>
#include <iterator>

#include "common/table/table_io.h"
#include "server/service/convert.h"
#include "tests/integration/server_harness.h"

namespace caustics::testing {
namespace {

using scene::Chain;

// A table that takes seconds on one thread (plane1k, res 256), so that a signal sent as
// soon as the job runs lands mid-computation.
scene::Scene slow_scene() {
    return load_scene_json(mirror_scene_json("plane1k.obj", 256, 1e-3));
}

// Requests the table and waits until its job reports RUNNING; returns the key.
std::string start_job(Stub& stub, const scene::Scene& sc) {
    upload_missing(stub, sc, Chain::R);
    v1::RequestPrecomputeResponse resp;
    const grpc::Status s = request(stub, spec_of(sc, Chain::R), &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(resp.state(), v1::TABLE_STATE_PENDING);
    v1::WatchJobRequest req;
    req.set_job_id(resp.job_id());
    auto ctx = context();
    auto reader = stub.WatchJob(ctx.get(), req);
    v1::JobProgress p;
    while (reader->Read(&p) && p.state() != v1::JOB_STATE_RUNNING) {
    }
    EXPECT_EQ(p.state(), v1::JOB_STATE_RUNNING);
    ctx->TryCancel();
    reader->Finish();
    return resp.table_key();
}

// Opens the DB read-only between runs: the file passes SQLite's integrity check, the job
// row is still `running` and there is no table row (nothing half-written is complete).
void expect_interrupted_state(const std::filesystem::path& db, const std::string& key) {
    store::OpenOptions options;
    options.read_only = true;
    auto st = store::SqliteStore::open(db, options);
    ASSERT_TRUE(st.has_value()) << st.error().message;
    const auto check = (*st)->integrity_check();
    ASSERT_TRUE(check.has_value());
    EXPECT_EQ(*check, "ok");
    const auto k = service::key_from_bytes(key, "key");
    ASSERT_TRUE(k.has_value());
    const auto table = (*st)->find_table(*k);
    ASSERT_TRUE(table.has_value());
    EXPECT_FALSE(table->has_value());
    const auto job = (*st)->find_job(*k);
    ASSERT_TRUE(job.has_value() && job->has_value());
    EXPECT_EQ((*job)->state, store::JobState::running);
    EXPECT_EQ((*job)->attempts, 1u);
}

v1::TableState state_of(Stub& stub, const std::string& key) {
    v1::GetTableInfoRequest req;
    req.set_table_key(key);
    v1::TableInfo info;
    auto ctx = context();
    EXPECT_TRUE(stub.GetTableInfo(ctx.get(), req, &info).ok());
    return info.state();
}

// After a restart: the interrupted job was requeued; watching by key sees it finish,
// and the table is exactly the in-process one.
void expect_restarted_and_correct(ChildServer& server, const scene::Scene& sc,
                                  const std::string& key) {
    auto stub = server.stub();
    EXPECT_EQ(state_of(*stub, key), v1::TABLE_STATE_PENDING);
    const auto progress = watch(*stub, key);
    ASSERT_FALSE(progress.empty());
    EXPECT_EQ(progress.back().state(), v1::JOB_STATE_SUCCEEDED);
    std::vector<std::uint8_t> bytes;
    ASSERT_TRUE(fetch(*stub, key, &bytes).ok());
    EXPECT_EQ(bytes, table::serialize(local_table(sc, Chain::R)));
    const v1::GetStatsResponse s = stats(*stub);
    EXPECT_EQ(s.computed(), 1u);  // only the restarted job completed
    EXPECT_EQ(s.tables(), 1u);
    std::uint64_t restarted = 0;
    for (const auto& c : s.counters())
        if (c.name() == "job_restarted")
            restarted = c.value();
    EXPECT_EQ(restarted, 1u);
    EXPECT_NE(server.log().find("restarted"), std::string::npos) << server.log();
}

TEST(ServerRestart, KillNineDuringPrecomputeThenRestart) {
    TempDir dir;
    const auto db = dir.path() / "cache.db";
    const scene::Scene sc = slow_scene();
    std::string key;
    {
        ChildServer server(dir.path(), db, {"--threads", "1"});
        auto stub = server.stub();
        key = start_job(*stub, sc);
        EXPECT_EQ(state_of(*stub, key), v1::TABLE_STATE_PENDING);  // still computing
        const int status = server.stop(SIGKILL);
        EXPECT_TRUE(WIFSIGNALED(status));
    }
    expect_interrupted_state(db, key);
    ChildServer server(dir.path(), db, {"--threads", "2"});
    expect_restarted_and_correct(server, sc, key);
}

TEST(ServerRestart, SigtermPastTheGracePeriodLeavesTheJobForTheNextStart) {
    TempDir dir;
    const auto db = dir.path() / "cache.db";
    const scene::Scene sc = slow_scene();
    std::string key;
    {
        ChildServer server(dir.path(), db, {"--threads", "1", "--grace", "0"});
        key = start_job(*server.stub(), sc);
        const int status = server.stop(SIGTERM);
        ASSERT_TRUE(WIFEXITED(status)) << server.log();
        EXPECT_EQ(WEXITSTATUS(status), 0);
        EXPECT_NE(server.log().find("restart on the next start"), std::string::npos)
            << server.log();
    }
    expect_interrupted_state(db, key);
    ChildServer server(dir.path(), db, {"--threads", "2"});
    expect_restarted_and_correct(server, sc, key);
}

TEST(ServerRestart, SigtermWhenIdleShutsDownCleanly) {
    TempDir dir;
    ChildServer server(dir.path(), dir.path() / "cache.db");
    stats(*server.stub());
    const int status = server.stop(SIGTERM);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    EXPECT_NE(server.log().find("shutdown clean"), std::string::npos) << server.log();
}

TEST(ServerRestart, CorruptBlobIsDetectedCountedAndRecomputed) {
    TempDir dir;
    const auto db = dir.path() / "cache.db";
    const scene::Scene sc = load_scene_json(mirror_scene_json("plane_low.obj", 64, 1e-2));
    std::vector<std::uint8_t> good;
    {
        InProcessServer server(db);
        good = obtain_table(*server.stub(), sc, Chain::R);
    }
    // The last connection closed: the WAL is checkpointed into the main file. Flip one
    // byte inside the stored payload (found by its magic), away from page headers.
    {
        std::ifstream in(db, std::ios::binary);
        std::vector<char> file((std::istreambuf_iterator<char>(in)), {});
        const std::string magic = "CAUSTBL1";
        const auto at = std::search(file.begin(), file.end(), magic.begin(), magic.end());
        ASSERT_NE(at, file.end()) << "payload magic not found in the DB file";
        std::size_t pos = static_cast<std::size_t>(at - file.begin()) + 40;
        if (pos % 4096 < 8)
            pos += 8;
        file[pos] = static_cast<char>(file[pos] ^ 0x5a);
        std::ofstream out(db, std::ios::binary | std::ios::trunc);
        out.write(file.data(), static_cast<std::streamsize>(file.size()));
    }
    InProcessServer server(db);
    auto stub = server.stub();
    v1::RequestPrecomputeResponse resp;
    ASSERT_TRUE(request(*stub, spec_of(sc, Chain::R), &resp).ok());
    EXPECT_EQ(resp.state(), v1::TABLE_STATE_PENDING);  // the corrupt entry is a miss
    watch(*stub, resp.table_key());
    std::vector<std::uint8_t> bytes;
    ASSERT_TRUE(fetch(*stub, resp.table_key(), &bytes).ok());
    EXPECT_EQ(bytes, good);
    const v1::GetStatsResponse s = stats(*stub);
    EXPECT_EQ(s.corrupt_entries(), 1u);
    EXPECT_EQ(s.computed(), 2u);
    EXPECT_EQ(s.misses(), 2u);
    EXPECT_EQ(s.hits(), 0u);
}

}  // namespace
}  // namespace caustics::testing

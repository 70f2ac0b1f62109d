// SPDX-License-Identifier: Apache-2.0
// Job rows (coalescing, life cycle, recovery after a restart) and eviction by key and by
// age, with dry runs.
#include <algorithm>

#include "store_test_util.h"

namespace caustics::store {
namespace {

using testing::FakeClock;
using testing::TempDir;

JobRecord job_for(const table::Table& t, std::vector<MeshHash> meshes = {}) {
    JobRecord job;
    job.key = t.header().key;
    job.spec = {1, 2, 3, static_cast<std::uint8_t>(t.res())};
    job.mesh_hashes = std::move(meshes);
    return job;
}

TEST(StoreJobs, IdenticalRequestsCoalesceUntilFinished) {
    TempDir dir;
    FakeClock clock;
    auto store = testing::open_store(dir / "cache.db", &clock);
    const auto t = testing::random_table(1, scene::Chain::R, 300);
    auto first = store->enqueue_job(job_for(t)).value();
    EXPECT_TRUE(first.created);
    EXPECT_EQ(first.job.state, JobState::queued);
    EXPECT_EQ(first.job.created_at, clock.now->load());
    auto second = store->enqueue_job(job_for(t)).value();
    EXPECT_FALSE(second.created);
    EXPECT_EQ(second.job, first.job);
    ASSERT_TRUE(store->start_job(t.header().key));
    EXPECT_EQ(store->start_job(t.header().key).error().code, ErrorCode::invalid_argument);
    EXPECT_FALSE(store->enqueue_job(job_for(t)).value().created);  // running: coalesce
    ASSERT_TRUE(store->set_job_progress(t.header().key, 0.25));
    auto running = store->find_job(t.header().key).value();
    ASSERT_TRUE(running);
    EXPECT_EQ(running->state, JobState::running);
    EXPECT_EQ(running->progress, 0.25);
    EXPECT_EQ(running->attempts, 1u);
    EXPECT_EQ(running->spec, job_for(t).spec);
    // Completing = storing the table: the job row turns complete in the same transaction.
    testing::put(*store, t);
    auto done = store->find_job(t.header().key).value();
    ASSERT_TRUE(done);
    EXPECT_EQ(done->state, JobState::complete);
    EXPECT_EQ(done->progress, 1.0);
    EXPECT_EQ(store->set_job_progress(t.header().key, 0.5).error().code, ErrorCode::not_found);
    // A finished job is replaced by a new request.
    EXPECT_TRUE(store->enqueue_job(job_for(t)).value().created);
    const auto stats = store->read_stats().value();
    EXPECT_EQ(stats.get(Statistic::job_queued), 2);
    EXPECT_EQ(stats.get(Statistic::job_coalesced), 2);
}

TEST(StoreJobs, FailedJobsKeepTheirErrorAndCanBeRequeued) {
    TempDir dir;
    auto store = testing::open_store(dir / "cache.db");
    const auto t = testing::random_table(2, scene::Chain::T, 300);
    ASSERT_TRUE(store->enqueue_job(job_for(t)));
    ASSERT_TRUE(store->start_job(t.header().key));
    ASSERT_TRUE(store->fail_job(t.header().key, "bounder ran out of memory"));
    auto failed = store->find_job(t.header().key).value();
    ASSERT_TRUE(failed);
    EXPECT_EQ(failed->state, JobState::failed);
    EXPECT_EQ(failed->error, "bounder ran out of memory");
    EXPECT_GT(failed->finished_at, 0);
    EXPECT_TRUE(store->enqueue_job(job_for(t)).value().created);
    EXPECT_TRUE(store->delete_job(t.header().key).value());
    EXPECT_FALSE(store->delete_job(t.header().key).value());
    EXPECT_EQ(store->fail_job(t.header().key, "x").error().code, ErrorCode::not_found);
    EXPECT_EQ(store->start_job(t.header().key).error().code, ErrorCode::not_found);
}

TEST(StoreJobs, RestartRequeuesInterruptedJobsOldestFirst) {
    TempDir dir;
    FakeClock clock;
    const auto a = testing::random_table(1, scene::Chain::R, 100);
    const auto b = testing::random_table(2, scene::Chain::R, 100);
    const auto c = testing::random_table(3, scene::Chain::R, 100);
    const auto d = testing::random_table(4, scene::Chain::R, 100);
    const auto mesh = testing::random_mesh(1, 2);
    {
        auto store = testing::open_store(dir / "cache.db", &clock);
        ASSERT_TRUE(store->enqueue_job(job_for(a, {mesh.hash})));
        clock.advance(1);
        ASSERT_TRUE(store->enqueue_job(job_for(b)));
        clock.advance(1);
        ASSERT_TRUE(store->enqueue_job(job_for(c)));
        clock.advance(1);
        ASSERT_TRUE(store->enqueue_job(job_for(d)));
        ASSERT_TRUE(store->start_job(a.header().key));
        ASSERT_TRUE(store->set_job_progress(a.header().key, 0.9));
        ASSERT_TRUE(store->start_job(c.header().key));
        testing::put(*store, c);  // c completed
        ASSERT_TRUE(store->start_job(d.header().key));
        ASSERT_TRUE(store->fail_job(d.header().key, "bad"));
        // "Crash": the store closes with a running.
    }
    auto store = testing::open_store(dir / "cache.db", &clock);
    auto queued = store->recover_jobs().value();
    ASSERT_EQ(queued.size(), 2u);
    EXPECT_EQ(queued[0].key, a.header().key);
    EXPECT_EQ(queued[0].progress, 0.0);
    EXPECT_EQ(queued[0].attempts, 1u);
    EXPECT_EQ(queued[0].mesh_hashes, std::vector<MeshHash>{mesh.hash});
    EXPECT_EQ(queued[1].key, b.header().key);
    EXPECT_EQ(store->read_stats().value().get(Statistic::job_restarted), 1);
    EXPECT_EQ(store->list_jobs().value().size(), 4u);
    EXPECT_FALSE(store->find_table(a.header().key).value());  // never a half table
    ASSERT_TRUE(store->start_job(a.header().key));
    EXPECT_EQ(store->find_job(a.header().key).value()->attempts, 2u);
}

TEST(StoreEvict, ByKey) {
    TempDir dir;
    auto store = testing::open_store(dir / "cache.db");
    const auto t = testing::random_table(1, scene::Chain::R, 300);
    testing::put(*store, t);
    EXPECT_TRUE(store->evict_table(t.header().key).value());
    EXPECT_FALSE(store->evict_table(t.header().key).value());
    EXPECT_FALSE(store->get_table(t.header().key, ReadMode::serve).value());
    EXPECT_EQ(store->read_stats().value().get(Statistic::table_evicted), 1);
    // Payload and mesh links went with the row.
    EXPECT_EQ(store->summarize().value().table_bytes, 0u);
    EXPECT_EQ(store->integrity_check().value(), "ok");
}

TEST(StoreEvict, OlderThanWithDryRunKeepsMeshesStillInUse) {
    TempDir dir;
    FakeClock clock;
    auto store = testing::open_store(dir / "cache.db", &clock);
    const auto m_old = testing::random_mesh(1, 2);   // used only by the old table
    const auto m_both = testing::random_mesh(2, 2);  // used by old and fresh tables
    const auto m_job = testing::random_mesh(3, 2);   // used by a queued job
    const auto m_free = testing::random_mesh(4, 2);  // used by nothing
    for (const auto* m : {&m_old, &m_both, &m_job, &m_free})
        ASSERT_TRUE(store->put_mesh(m->hash, m->bytes));
    const auto old1 = testing::random_table(1, scene::Chain::R, 300);
    const auto old2 = testing::random_table(2, scene::Chain::T, 300);
    testing::put(*store, old1, {m_old.hash, m_both.hash});
    testing::put(*store, old2, {m_both.hash});
    const auto pending = testing::random_table(9, scene::Chain::R, 10);
    ASSERT_TRUE(store->enqueue_job(job_for(pending, {m_job.hash})));
    clock.advance(40 * 86400);
    const auto fresh = testing::random_table(3, scene::Chain::R, 300);
    testing::put(*store, fresh, {m_both.hash});
    // old2 was served recently: it stays.
    clock.advance(20 * 86400);
    ASSERT_TRUE(store->get_table(old2.header().key, ReadMode::serve).value());
    clock.advance(1);

    auto keys = [](const EvictReport& r) {
        std::vector<TableKey> k;
        for (const auto& t : r.tables)
            k.push_back(t.key);
        return k;
    };
    auto hashes = [](const EvictReport& r) {
        std::vector<MeshHash> h;
        for (const auto& m : r.meshes)
            h.push_back(m.hash);
        std::sort(h.begin(), h.end());
        return h;
    };
    auto expected_meshes = std::vector<MeshHash>{m_old.hash, m_free.hash};
    std::sort(expected_meshes.begin(), expected_meshes.end());

    const auto dry = store->evict_older_than(30 * 86400, true).value();
    EXPECT_EQ(keys(dry), std::vector<TableKey>{old1.header().key});
    EXPECT_EQ(hashes(dry), expected_meshes);
    EXPECT_EQ(store->list_tables(std::nullopt).value().size(), 3u);  // dry: nothing gone
    EXPECT_EQ(store->list_meshes().value().size(), 4u);

    const auto real = store->evict_older_than(30 * 86400, false).value();
    EXPECT_EQ(keys(real), keys(dry));
    EXPECT_EQ(hashes(real), hashes(dry));
    EXPECT_EQ(real.bytes, dry.bytes);
    EXPECT_FALSE(store->find_table(old1.header().key).value());
    EXPECT_TRUE(store->find_table(old2.header().key).value());
    EXPECT_TRUE(store->find_table(fresh.header().key).value());
    EXPECT_TRUE(store->has_mesh(m_both.hash).value());
    EXPECT_TRUE(store->has_mesh(m_job.hash).value());
    EXPECT_FALSE(store->has_mesh(m_old.hash).value());
    const auto stats = store->read_stats().value();
    EXPECT_EQ(stats.get(Statistic::table_evicted), 1);
    EXPECT_EQ(stats.get(Statistic::mesh_evicted), 2);
    EXPECT_TRUE(store->evict_older_than(30 * 86400, false).value().tables.empty());
    EXPECT_FALSE(store->evict_older_than(-1, true));
    EXPECT_EQ(store->integrity_check().value(), "ok");
}

} // namespace
} // namespace caustics::store

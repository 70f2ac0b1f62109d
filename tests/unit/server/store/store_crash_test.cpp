// SPDX-License-Identifier: Apache-2.0
// Crash safety (a child process writing tables is SIGKILLed at seeded random moments;
// the file must reopen healthy with only complete, valid tables) and concurrency
// (readers during a writer, in one process and across two store objects).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <thread>

#include "store_test_util.h"

namespace caustics::store {
namespace {

using testing::TempDir;

constexpr int k_keys = 24;

// The table stored under key slot k: deterministic, so any table read back can be
// compared bit for bit.
std::vector<table::Table> expected_tables() {
    const scene::Chain chains[] = {scene::Chain::R, scene::Chain::T, scene::Chain::RT};
    std::vector<table::Table> out;
    for (int k = 0; k < k_keys; ++k)
        out.push_back(testing::random_table(1000 + k, chains[k % 3], 40'000, 32));
    return out;
}

// The child: enqueue, start, store, sometimes evict or replace, forever. Never returns.
[[noreturn]] void writer_child(const std::filesystem::path& path, std::uint64_t seed,
                               const std::vector<table::Table>& tables,
                               const std::vector<std::vector<std::uint8_t>>& payloads) {
    OpenOptions options;
    auto store = SqliteStore::open(path, options);
    if (!store)
        ::_exit(3);
    std::mt19937_64 rng(seed);
    for (;;) {
        const std::size_t k = rng() % tables.size();
        const TableKey& key = tables[k].header().key;
        if (rng() % 8 == 0) {
            (void)(*store)->evict_table(key);
            continue;
        }
        JobRecord job;
        job.key = key;
        job.spec = {static_cast<std::uint8_t>(k)};
        (void)(*store)->enqueue_job(job);
        (void)(*store)->start_job(key);
        (void)(*store)->set_job_progress(key, 0.5);
        if (!(*store)->put_table(make_table_record(tables[k], {}, "child", 0.1), payloads[k]))
            ::_exit(4);
        (void)(*store)->add_stat(Statistic::table_computed, 1);
    }
}

TEST(StoreCrash, KillDashNineAtRandomMomentsLeavesOnlyCompleteTables) {
    TempDir dir;
    const auto path = dir / "cache.db";
    const auto tables = expected_tables();
    std::vector<std::vector<std::uint8_t>> payloads;
    std::map<TableKey, std::size_t> slot;
    for (std::size_t k = 0; k < tables.size(); ++k) {
        payloads.push_back(table::serialize(tables[k]));
        slot[tables[k].header().key] = k;
    }
    std::mt19937_64 rng(20250607);
    std::size_t max_present = 0;
    std::int64_t interrupted = 0;
    constexpr int k_rounds = 12;
    for (int round = 0; round < k_rounds; ++round) {
        // Round 0 kills almost at once (during the schema creation or the first table).
        const auto delay = std::chrono::microseconds(round == 0 ? rng() % 3000
                                                                : 2000 + rng() % 150'000);
        const pid_t child = ::fork();
        ASSERT_GE(child, 0);
        if (child == 0)
            writer_child(path, rng(), tables, payloads);
        std::this_thread::sleep_for(delay);
        ASSERT_EQ(::kill(child, SIGKILL), 0);
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);
        ASSERT_TRUE(WIFSIGNALED(status)) << "child exited with " << WEXITSTATUS(status)
                                         << " in round " << round;

        auto store = testing::open_store(path);
        ASSERT_TRUE(store) << "round " << round;
        EXPECT_EQ(store->integrity_check().value(), "ok") << "round " << round;
        const auto rows = store->list_tables(std::nullopt).value();
        max_present = std::max(max_present, rows.size());
        for (const auto& row : rows) {
            const auto it = slot.find(row.key);
            ASSERT_NE(it, slot.end()) << "unknown key in round " << round;
            auto back = store->get_table(row.key, ReadMode::inspect);
            ASSERT_TRUE(back && *back) << "round " << round << " slot " << it->second;
            EXPECT_TRUE(testing::identical(**back, tables[it->second]))
                << "round " << round << " slot " << it->second;
        }
        const auto jobs = store->list_jobs().value();
        for (const auto& job : jobs) {
            const bool has_table = store->find_table(job.key).value().has_value();
            if (job.state == JobState::complete) {
                EXPECT_TRUE(has_table) << "complete job without its table, round " << round;
            }
        }
        EXPECT_EQ(store->read_stats().value().get(Statistic::store_corrupt_entry), 0);
        // What a restarted server does: requeue interrupted jobs.
        const auto before = store->read_stats().value().get(Statistic::job_restarted);
        const auto requeued = store->recover_jobs().value();
        interrupted += store->read_stats().value().get(Statistic::job_restarted) - before;
        for (const auto& job : requeued)
            EXPECT_EQ(job.state, JobState::queued);
    }
    std::printf("%d kills: up to %zu tables present, %lld jobs interrupted mid-way\n",
                k_rounds, max_present, static_cast<long long>(interrupted));
    // The child must have got somewhere, or the test proved nothing.
    EXPECT_GT(max_present, 3u);
}

TEST(StoreConcurrency, ReadersDuringAWriterSeeWholeTablesOnly) {
    TempDir dir;
    const auto path = dir / "cache.db";
    const auto tables = expected_tables();
    auto store = testing::open_store(path);
    ASSERT_TRUE(store);
    auto second = testing::open_store(path, nullptr, true);  // like another process
    ASSERT_TRUE(second);
    std::atomic<bool> done{false};
    std::atomic<long> hits{0}, reads{0}, errors{0}, mismatches{0};
    auto reader = [&](Store* s, std::uint64_t seed) {
        std::mt19937_64 rng(seed);
        while (!done.load()) {
            const std::size_t k = rng() % tables.size();
            auto got = s->get_table(tables[k].header().key, ReadMode::serve);
            ++reads;
            if (!got) {
                ++errors;
                continue;
            }
            if (*got) {
                ++hits;
                if (!testing::identical(**got, tables[k]))
                    ++mismatches;
            }
            if (rng() % 16 == 0 && !s->list_tables(std::nullopt))
                ++errors;
        }
    };
    std::vector<std::thread> threads;
    for (int r = 0; r < 3; ++r)
        threads.emplace_back(reader, store.get(), 10 + r);
    threads.emplace_back(reader, second.get(), 99);
    std::mt19937_64 rng(7);
    for (int pass = 0; pass < 3; ++pass) {
        for (std::size_t k = 0; k < tables.size(); ++k) {
            testing::put(*store, tables[k]);
            if (rng() % 5 == 0) {
                ASSERT_TRUE(store->evict_table(tables[rng() % tables.size()].header().key));
            }
        }
    }
    done = true;
    for (auto& t : threads)
        t.join();
    EXPECT_EQ(errors.load(), 0);
    EXPECT_EQ(mismatches.load(), 0);
    EXPECT_GT(hits.load(), 0);
    EXPECT_EQ(store->integrity_check().value(), "ok");
}

} // namespace
} // namespace caustics::store

// SPDX-License-Identifier: Apache-2.0
// The embedded service stores a computed table while its render goes on (issue 16): the
// render gets the table as soon as it is encoded, the store is still running then, the
// stored copy equals the one handed over, and a failed store is reported by
// wait_for_jobs without losing the table (nor leaving half a table in the file). Real
// SQLite file; a second raw connection holds the write lock or refuses the insert.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "client/net/embedded.h"
#include "client/net/table_fetch.h"
#include "client/net/table_spec.h"
#include "common/table/table_io.h"
#include "tests/integration/worker_test_env.h"

namespace caustics::net {
namespace {

// A raw connection to the cache file (the test's own, beside the service's).
class RawDb {
  public:
    explicit RawDb(const std::filesystem::path& path) {
        EXPECT_EQ(sqlite3_open(path.c_str(), &m_db), SQLITE_OK);
        sqlite3_busy_timeout(m_db, 5000);
    }
    ~RawDb() { sqlite3_close(m_db); }
    RawDb(const RawDb&) = delete;
    RawDb& operator=(const RawDb&) = delete;
    int exec(const std::string& sql) {
        char* message = nullptr;
        const int rc = sqlite3_exec(m_db, sql.c_str(), nullptr, nullptr, &message);
        EXPECT_EQ(rc, SQLITE_OK) << sql << ": " << (message ? message : "");
        sqlite3_free(message);
        return rc;
    }
    long long count(const std::string& table) {
        sqlite3_stmt* stmt = nullptr;
        sqlite3_prepare_v2(m_db, ("SELECT count(*) FROM " + table).c_str(), -1, &stmt, nullptr);
        long long n = -1;
        if (stmt && sqlite3_step(stmt) == SQLITE_ROW)
            n = sqlite3_column_int64(stmt, 0);
        sqlite3_finalize(stmt);
        return n;
    }

  private:
    sqlite3* m_db = nullptr;
};

FetchOptions handing_over(EmbeddedService& service) {
    FetchOptions fo;
    fo.progress = false;
    fo.computed_here = [&service](const table::TableKey& key) {
        return service.take_computed(key);
    };
    return fo;
}

TEST(WorkerStore, TheRenderGetsTheTableWhileItsStoreWaitsAndTheStoredCopyEqualsIt) {
    testing::TempDir dir;
    const auto db = dir.path() / "cache.db";
    EmbeddedOptions options;
    options.db_path = db;
    options.threads = 1;
    options.hand_over_computed = true;
    // While the job computes (its first progress tick) and once the service has done
    // its writes for the request (the fetch's note on RequestPrecompute's reply), a
    // second connection takes the write lock: the job's store waits for it, the fetch
    // must not.
    std::unique_ptr<RawDb> holder;
    std::atomic<bool> requested{false};
    std::atomic<bool> locked{false};
    options.heartbeat_interval = std::chrono::milliseconds(0);
    options.heartbeat = [&](const std::string&) {
        if (!locked.exchange(true)) {
            const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
            while (!requested.load() && std::chrono::steady_clock::now() < give_up)
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            holder = std::make_unique<RawDb>(db);
            holder->exec("BEGIN IMMEDIATE");
        }
    };
    const scene::Scene sc = testing::load_scene_text(testing::mirror_scene(64, 1, 1));
    const SceneRequests requests = scene_requests(sc);
    auto service = EmbeddedService::start(options);
    ASSERT_TRUE(service.has_value()) << service.error().message;
    auto client = (*service)->client();
    FetchOptions fo = handing_over(**service);
    fo.note = [&](const std::string& line) {
        if (line.find("precomputing") != std::string::npos)
            requested = true;
    };
    FetchReport report;
    auto tables = fetch_scene_tables(*client, requests, fo, &report);
    ASSERT_TRUE(tables.has_value()) << tables.error().message;
    ASSERT_TRUE(locked.load());
    EXPECT_EQ(report.handed_over, 1u);
    EXPECT_EQ(report.table_bytes, 0u);
    // The table is here, its store is not done: the lock is still held.
    EXPECT_TRUE((*service)->jobs_pending());
    RawDb reader(db);
    EXPECT_EQ(reader.count("payloads"), 0);
    const std::vector<std::uint8_t> handed = table::serialize(tables->front());
    holder->exec("ROLLBACK");
    EXPECT_TRUE((*service)->wait_for_jobs().empty());
    EXPECT_FALSE((*service)->jobs_pending());
    EXPECT_EQ(reader.count("payloads"), 1);
    service->reset();
    // The next run fetches it from the file: byte for byte the table handed over.
    options.heartbeat = {};
    auto again = EmbeddedService::start(options);
    ASSERT_TRUE(again.has_value()) << again.error().message;
    auto client2 = (*again)->client();
    FetchReport report2;
    auto fetched = fetch_scene_tables(*client2, requests, handing_over(**again), &report2);
    ASSERT_TRUE(fetched.has_value()) << fetched.error().message;
    EXPECT_EQ(report2.hits, 1u);
    EXPECT_EQ(report2.handed_over, 0u);
    EXPECT_GT(report2.table_bytes, 0u);
    EXPECT_EQ(table::serialize(fetched->front()), handed);
}

TEST(WorkerStore, AFailedStoreIsReportedTheTableKeptAndTheFileLeftWithoutIt) {
    testing::TempDir dir;
    const auto db = dir.path() / "cache.db";
    EmbeddedOptions options;
    options.db_path = db;
    options.threads = 1;
    options.hand_over_computed = true;
    const scene::Scene sc = testing::load_scene_text(testing::mirror_scene(64, 1, 1));
    const SceneRequests requests = scene_requests(sc);
    {
        auto service = EmbeddedService::start(options);  // creates the schema
        ASSERT_TRUE(service.has_value()) << service.error().message;
    }
    {
        RawDb raw(db);  // the payload insert fails inside put_table's transaction
        raw.exec(
            "CREATE TRIGGER refuse_payloads BEFORE INSERT ON payloads BEGIN "
            "SELECT RAISE(ABORT, 'test refuses payloads'); END");
    }
    auto service = EmbeddedService::start(options);
    ASSERT_TRUE(service.has_value()) << service.error().message;
    auto client = (*service)->client();
    FetchReport report;
    auto tables = fetch_scene_tables(*client, requests, handing_over(**service), &report);
    ASSERT_TRUE(tables.has_value()) << tables.error().message;
    EXPECT_EQ(report.handed_over, 1u);
    EXPECT_GT(tables->front().entry_count(), 0u);
    const std::vector<std::string> failures = (*service)->wait_for_jobs();
    ASSERT_EQ(failures.size(), 1u);
    EXPECT_NE(failures[0].find("storing the table failed"), std::string::npos) << failures[0];
    EXPECT_NE(failures[0].find("test refuses payloads"), std::string::npos) << failures[0];
    service->reset();
    RawDb raw(db);
    EXPECT_EQ(raw.count("tables"), 0);  // the transaction's row insert was rolled back
    EXPECT_EQ(raw.count("payloads"), 0);
    raw.exec("DROP TRIGGER refuse_payloads");
    // The next run computes it again (and stores it now).
    auto again = EmbeddedService::start(options);
    ASSERT_TRUE(again.has_value()) << again.error().message;
    auto client2 = (*again)->client();
    FetchReport report2;
    auto computed = fetch_scene_tables(*client2, requests, handing_over(**again), &report2);
    ASSERT_TRUE(computed.has_value()) << computed.error().message;
    EXPECT_EQ(report2.computed, 1u);
    EXPECT_TRUE((*again)->wait_for_jobs().empty());
    EXPECT_EQ(raw.count("payloads"), 1);
}

}  // namespace
}  // namespace caustics::net

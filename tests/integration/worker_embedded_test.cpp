// SPDX-License-Identifier: Apache-2.0
// The embedded service's sign of life (issue 14.11): with a heartbeat sink, a running job
// sends progress lines (caustics-render prints them when no progress bar shows: -q, or
// no terminal). The hand-over of computed tables (issue 16): a render gets the table its
// embedded job computed without fetching the stored copy, and it is the same table.
#include <gtest/gtest.h>

#include <mutex>
#include <string>
#include <vector>

#include "client/net/embedded.h"
#include "client/net/table_fetch.h"
#include "client/net/table_spec.h"
#include "common/table/table_io.h"
#include "tests/integration/worker_test_env.h"

namespace caustics::net {
namespace {

TEST(WorkerEmbedded, ARunningJobSendsHeartbeatLines) {
    testing::TempDir dir;
    std::mutex mutex;
    std::vector<std::string> lines;
    EmbeddedOptions options;
    options.db_path = dir.path() / "cache.db";
    options.threads = 1;
    options.heartbeat_interval = std::chrono::milliseconds(0);  // every progress tick
    options.heartbeat = [&](const std::string& line) {
        std::lock_guard<std::mutex> lock(mutex);
        lines.push_back(line);
    };
    auto service = EmbeddedService::start(options);
    ASSERT_TRUE(service.has_value()) << service.error().message;
    auto client = (*service)->client();
    const scene::Scene sc = testing::load_scene_text(testing::mirror_scene(64, 1, 1));
    FetchOptions fo;
    fo.progress = false;
    FetchReport report;
    auto tables = fetch_scene_tables(*client, scene_requests(sc), fo, &report);
    ASSERT_TRUE(tables.has_value()) << tables.error().message;
    EXPECT_EQ(report.computed, 1u);
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_FALSE(lines.empty());
    EXPECT_NE(lines.front().find("job 1 table "), std::string::npos) << lines.front();
    EXPECT_NE(lines.front().find(" triangles), "), std::string::npos) << lines.front();
}

TEST(WorkerEmbedded, ComputedTablesAreHandedOverNotFetchedAndEqualTheStoredOnes) {
    testing::TempDir dir;
    EmbeddedOptions options;
    options.db_path = dir.path() / "cache.db";
    options.threads = 2;
    options.hand_over_computed = true;
    const scene::Scene sc = testing::load_scene_text(testing::mirror_scene(64, 2, 2));
    const SceneRequests requests = scene_requests(sc);
    ASSERT_EQ(requests.tables.size(), 2u);
    std::vector<std::vector<std::uint8_t>> handed;
    {
        auto service = EmbeddedService::start(options);
        ASSERT_TRUE(service.has_value()) << service.error().message;
        auto client = (*service)->client();
        FetchOptions fo;
        fo.progress = false;
        fo.computed_here = [&](const table::TableKey& key) {
            return (*service)->take_computed(key);
        };
        FetchReport report;
        auto tables = fetch_scene_tables(*client, requests, fo, &report);
        ASSERT_TRUE(tables.has_value()) << tables.error().message;
        EXPECT_EQ(report.computed, 2u);
        EXPECT_EQ(report.handed_over, 2u);
        EXPECT_EQ(report.table_bytes, 0u);  // nothing streamed
        for (std::size_t k = 0; k < tables->size(); ++k) {
            EXPECT_EQ((*tables)[k].header().key, requests.tables[k].key);
            EXPECT_EQ((*tables)[k].header().light, requests.tables[k].light_index);
            handed.push_back(table::serialize((*tables)[k]));
        }
        // Taken once: a second ask finds nothing.
        EXPECT_FALSE((*service)->take_computed(requests.tables[0].key).has_value());
    }
    // A new service fetches the stored copies: byte for byte the tables handed over.
    options.hand_over_computed = false;
    auto service = EmbeddedService::start(options);
    ASSERT_TRUE(service.has_value()) << service.error().message;
    auto client = (*service)->client();
    FetchOptions fo;
    fo.progress = false;
    FetchReport report;
    auto tables = fetch_scene_tables(*client, requests, fo, &report);
    ASSERT_TRUE(tables.has_value()) << tables.error().message;
    EXPECT_EQ(report.hits, 2u);
    EXPECT_EQ(report.handed_over, 0u);
    EXPECT_GT(report.table_bytes, 0u);
    ASSERT_EQ(tables->size(), handed.size());
    for (std::size_t k = 0; k < handed.size(); ++k)
        EXPECT_EQ(table::serialize((*tables)[k]), handed[k]) << "table " << k;
}

TEST(WorkerEmbedded, WithoutHandOverComputedTablesAreStreamed) {
    testing::TempDir dir;
    EmbeddedOptions options;
    options.db_path = dir.path() / "cache.db";
    options.threads = 1;
    auto service = EmbeddedService::start(options);
    ASSERT_TRUE(service.has_value()) << service.error().message;
    auto client = (*service)->client();
    const scene::Scene sc = testing::load_scene_text(testing::mirror_scene(64, 1, 1));
    const SceneRequests requests = scene_requests(sc);
    FetchOptions fo;
    fo.progress = false;
    fo.computed_here = [&](const table::TableKey& key) {
        return (*service)->take_computed(key);
    };
    FetchReport report;
    auto tables = fetch_scene_tables(*client, requests, fo, &report);
    ASSERT_TRUE(tables.has_value()) << tables.error().message;
    EXPECT_EQ(report.computed, 1u);
    EXPECT_EQ(report.handed_over, 0u);  // hand_over_computed off: nothing kept
    EXPECT_GT(report.table_bytes, 0u);
}

}  // namespace
}  // namespace caustics::net

// SPDX-License-Identifier: Apache-2.0
// The embedded service's sign of life (issue 14.11): with a heartbeat sink, a running job
// sends progress lines (caustics-render prints them when no progress bar shows: -q, or
// no terminal).
#include <gtest/gtest.h>

#include <mutex>
#include <string>
#include <vector>

#include "client/net/embedded.h"
#include "client/net/table_fetch.h"
#include "client/net/table_spec.h"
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

}  // namespace
}  // namespace caustics::net

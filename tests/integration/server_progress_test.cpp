// SPDX-License-Identifier: Apache-2.0
// caustics-server's job progress while a job runs: WatchJob streams live triangle counts
// (from bounds::ComputeOptions::on_progress), and the store's job row gets the progress
// fraction as it advances (throttled writes), both never going backwards.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "server/service/convert.h"
#include "tests/integration/server_harness.h"

namespace caustics::testing {
namespace {

using scene::Chain;

TEST(ServerProgress, WatchJobAndTheJobRowReportLiveMonotoneProgress) {
    TempDir dir;
    service::CoreOptions core;
    core.scheduler.threads = 1;  // one bounder thread: about a thousand triangles in turn
    core.scheduler.progress_write_interval = std::chrono::milliseconds(20);
    InProcessServer server(dir.path() / "cache.db", core);
    auto stub = server.stub();
    const scene::Scene sc = load_scene_json(mirror_scene_json("plane1k.obj", 16, 1e-2));
    const std::uint64_t total = sc.meshes[0].usable_triangle_count();
    ASSERT_GT(total, 500u);
    ASSERT_EQ(upload_missing(*stub, sc, Chain::R), 1);
    v1::RequestPrecomputeResponse resp;
    ASSERT_TRUE(request(*stub, spec_of(sc, Chain::R), &resp).ok());
    ASSERT_EQ(resp.state(), v1::TABLE_STATE_PENDING);
    const auto key = service::key_from_bytes(resp.table_key(), "table_key");
    ASSERT_TRUE(key.has_value());

    // The job row, read from the store while the watcher follows the job.
    std::vector<double> row_progress;
    std::atomic<bool> watching{true};
    std::thread poller([&] {
        while (watching.load()) {
            const auto job = server.core().store().find_job(*key);
            if (job && *job && (*job)->state == store::JobState::running)
                row_progress.push_back((*job)->progress);
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
    });
    const std::vector<v1::JobProgress> progress = watch(*stub, resp.table_key());
    watching.store(false);
    poller.join();

    ASSERT_FALSE(progress.empty());
    EXPECT_EQ(progress.back().state(), v1::JOB_STATE_SUCCEEDED);
    EXPECT_EQ(progress.back().triangles_done(), total);
    EXPECT_EQ(progress.back().triangles_total(), total);
    std::size_t live = 0;  // messages of a running job part way through
    for (std::size_t k = 0; k < progress.size(); ++k) {
        const v1::JobProgress& p = progress[k];
        if (p.state() == v1::JOB_STATE_RUNNING && p.triangles_done() > 0 &&
            p.triangles_done() < p.triangles_total()) {
            ++live;
            EXPECT_EQ(p.triangles_total(), total);
        }
        if (k > 0) {
            EXPECT_GE(p.triangles_done(), progress[k - 1].triangles_done()) << "message " << k;
        }
    }
    std::printf("[ INFO ] %zu messages, %zu part way, job %.0f ms; %zu job row reads\n",
                progress.size(), live, progress.back().elapsed_ms(), row_progress.size());
    EXPECT_GT(live, 0u) << "no message showed 0 < done < total";

    std::size_t partial_rows = 0;
    for (std::size_t k = 0; k < row_progress.size(); ++k) {
        partial_rows += row_progress[k] > 0.0 && row_progress[k] < 1.0;
        if (k > 0) {
            EXPECT_GE(row_progress[k], row_progress[k - 1]) << "read " << k;
        }
    }
    EXPECT_GT(partial_rows, 0u) << "the job row never showed 0 < progress < 1";
    const auto finished = server.core().store().find_job(*key);
    ASSERT_TRUE(finished && *finished);
    EXPECT_EQ((*finished)->state, store::JobState::complete);
    EXPECT_EQ((*finished)->progress, 1.0);
}

}  // namespace
}  // namespace caustics::testing

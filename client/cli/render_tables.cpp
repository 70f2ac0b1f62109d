// SPDX-License-Identifier: Apache-2.0
#include "client/cli/render_tables.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include <unistd.h>

#include "client/net/cache_client.h"
#include "client/net/embedded.h"
#include "client/net/table_fetch.h"
#include "client/net/table_spec.h"
#include "common/bounds/table_compute.h"
#include "common/util/log.h"
#include "common/util/token_file.h"

namespace caustics::cli {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void note(const std::string& line) {
    std::fprintf(stderr, "caustics-render: %s\n", line.c_str());
}

// The in-process bounder (no service): the fallback, and what caustics-bounds does.
Result<AcquiredTables> compute_here(const scene::Scene& scene, const TableSource& request) {
    bounds::ComputeOptions options;
    options.threads = request.threads;
    options.progress = request.progress;
    CAUSTICS_TRY_ASSIGN(bounds::ComputeResult computed, bounds::compute_tables(scene, options));
    AcquiredTables out;
    out.tables = std::move(computed.tables);
    out.warnings = std::move(computed.skipped);
    out.computed = out.tables.size();
    out.source = "computed in-process, not cached";
    return out;
}

// Fetches the tables through `client` (remote or embedded).
Result<AcquiredTables> fetch(net::CacheClient& client, const net::SceneRequests& requests,
                             const TableSource& request, const std::string& name,
                             net::EmbeddedService* embedded = nullptr) {
    CAUSTICS_TRY(client.wait_connected());
    net::FetchOptions options;
    if (embedded)  // computed here: used as computed, not fetched back from the DB
        options.computed_here = [embedded](const table::TableKey& key) {
            return embedded->take_computed(key);
        };
    options.progress = request.progress;
    if (request.progress)
        options.note = note;
    net::FetchReport report;
    CAUSTICS_TRY_ASSIGN(std::vector<table::Table> tables,
                        net::fetch_scene_tables(client, requests, options, &report));
    AcquiredTables out;
    out.tables = std::move(tables);
    out.warnings = requests.skipped;
    out.cached = report.hits;
    out.computed = report.computed;
    char text[256];
    std::snprintf(text, sizeof text,
                  "%s: %zu cached, %zu computed, %zu meshes uploaded, %.1f MB fetched, %s "
                  "start",
                  name.c_str(), report.hits, report.computed, report.meshes_uploaded,
                  static_cast<double>(report.table_bytes) / 1e6,
                  report.computed == 0 ? "warm" : "cold");
    out.source = text;
    return out;
}

// While alive, the embedded service's info lines ("job 1 queued", "table served") stay
// quiet unless CAUSTICS_LOG asks for them: the worker prints its own notes.
class QuietService {
  public:
    QuietService() : m_old(log::threshold()) {
        if (std::getenv("CAUSTICS_LOG") == nullptr && m_old < log::Level::warn)
            log::set_threshold(log::Level::warn);
    }
    ~QuietService() { log::set_threshold(m_old); }
    QuietService(const QuietService&) = delete;
    QuietService& operator=(const QuietService&) = delete;

  private:
    log::Level m_old;
};

}  // namespace

Result<AcquiredTables> acquire_tables(const scene::Scene& scene, const TableSource& request) {
    const auto start = std::chrono::steady_clock::now();
    if (scene.caustics.grid_resolution > bounds::k_max_bounds_res)
        return compute_here(scene, request);  // fails with the bounder's message
    const net::SceneRequests requests = net::scene_requests(scene);
    Result<AcquiredTables> got = fail(ErrorCode::internal, "no source tried");
    std::string what;
    if (requests.tables.empty()) {
        // Nothing to precompute: no service is contacted and no DB is created.
        AcquiredTables none;
        none.warnings = requests.skipped;
        none.source = "no table needed";
        got = std::move(none);
    } else if (request.server) {
        what = "server " + request.server->address;
        net::ClientOptions options;
        if (request.server->token_file) {  // a bad file is the caller's error: no fallback
            CAUSTICS_TRY_ASSIGN(options.token,
                                read_token_file(*request.server->token_file));
        }
        auto client = net::CacheClient::connect(request.server->address, options);
        got = fetch(*client, requests, request, what);
    } else {
        const QuietService quiet;
        net::EmbeddedOptions options;
        if (request.cache_db)
            options.db_path = *request.cache_db;
        options.threads = request.threads;
        options.hand_over_computed = true;
        // No progress bar (-q, or stderr not a terminal): a line a minute while a table
        // is computed, so a long precompute still shows a sign of life.
        if (!request.progress || !isatty(STDERR_FILENO))
            options.heartbeat = [](const std::string& line) {
                std::fprintf(stderr, "caustics-render: computing: %s\n", line.c_str());
            };
        auto service = net::EmbeddedService::start(options);
        if (!service) {
            what = "the embedded cache";
            got = tl::unexpected(service.error());
        } else {
            what = "embedded cache " + (*service)->db_path().string();
            auto client = (*service)->client();
            got = fetch(*client, requests, request, what, service->get());
        }
    }
    if (!got) {
        if (request.require_server)
            return fail(got.error().code, got.error().message + " (--require-server: not "
                                                                "computing the tables here)");
        // Said at once (before the computation), whatever the verbosity.
        std::fprintf(stderr,
                     "caustics-render: warning: %s could not deliver the tables: %s\n"
                     "caustics-render: warning: computing them in-process instead (same "
                     "bounder, unbiased, not cached; --require-server fails instead)\n",
                     what.c_str(), got.error().message.c_str());
        got = compute_here(scene, request);
    }
    if (got)
        got->seconds = seconds_since(start);
    return got;
}

}  // namespace caustics::cli

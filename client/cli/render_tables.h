// SPDX-License-Identifier: Apache-2.0
// Where caustics-render gets its bound tables (DESIGN.md §2): from a remote cache service
// (--server HOST:PORT) or, by default, from the same service embedded in the process on
// a local SQLite file ($XDG_CACHE_HOME/caustics/cache.db, or --cache-db). Either way the
// worker hashes its meshes locally, uploads only what the service lacks, waits for the
// precompute jobs (progress on a terminal) and streams the tables. When the service
// cannot deliver, the tables are computed in-process instead (the same bounder: still
// unbiased, just not cached), unless --require-server asks to fail.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/scene/scene.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::cli {

// A remote cache service and how to authenticate to it.
struct RemoteService {
    std::string address;                    // --server HOST:PORT
    std::optional<std::string> token_file;  // --token-file PATH: the shared secret
};

// Where and how caustics-render obtains its tables (the --server/--cache-db flags); not
// to be confused with bounds::TablePlan, what one table depends on.
struct TableSource {
    std::optional<RemoteService> server;  // --server [--token-file]; absent: embedded
    int threads = 0;                      // 0: all cores
    bool progress = true;                 // progress bars and notes on a terminal
    bool require_server = false;          // --require-server: no in-process fallback
    std::optional<std::string> cache_db;  // --cache-db PATH (embedded mode)
};

// The embedded service of a render whose jobs still store tables they handed over
// (render_tables.cpp).
class PendingStores;

struct AcquiredTables {
    std::vector<table::Table> tables;   // one per (chain, light, receiver) computed
    std::vector<std::string> warnings;  // chains not available, fallbacks, with why
    double seconds = 0.0;               // wall time to obtain them (precompute or fetch)
    std::string source;                 // e.g. "server 10.0.0.2:50051: 2 cached, 0 computed"
    std::size_t cached = 0;             // tables the service already had (warm start)
    std::size_t computed = 0;           // tables computed now (service job or in-process)
    // Embedded service, cold start: the computed tables are handed over before they are
    // stored, and the service's jobs store them while the render runs. Destroying this
    // (with the AcquiredTables, at the end of main) waits for them, with a status line,
    // and warns of each store that failed (the render's output stands; the next render
    // computes that table again). Null when nothing is being stored.
    std::shared_ptr<PendingStores> pending_stores;
};

// Returns every table the scene calls for. Fails when the scene's parameters exceed the
// bounder's limits, when the token file cannot be read or holds no valid token
// (read_token_file, common/util/token_file.h), and — with require_server — when the service (remote, or
// embedded: its DB) cannot deliver: io_error for timeouts and connection failures, else
// the service's error.
Result<AcquiredTables> acquire_tables(const scene::Scene& scene, const TableSource& request);

}  // namespace caustics::cli

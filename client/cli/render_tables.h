// SPDX-License-Identifier: Apache-2.0
// Where caustics-render gets its bound tables. Today: computed in-process by the bounder
// library (bounds::compute_tables). The cache-service issue replaces the body of
// acquire_tables with the embedded / remote service (DESIGN.md §2); callers keep this
// interface.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/scene/scene.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::cli {

struct TableRequest {
    std::optional<std::string> server;  // --server HOST:PORT; absent: embedded
    int threads = 0;                    // 0: all cores
    bool progress = true;               // progress bars on a terminal
};

struct AcquiredTables {
    std::vector<table::Table> tables;   // one per (chain, light, receiver) computed
    std::vector<std::string> warnings;  // chains called for but not available, with why
    double seconds = 0.0;               // wall time to obtain them (precompute or fetch)
};

// Returns every table the scene calls for. Fails (invalid_argument) when --server is
// given (not available yet) or the scene's parameters exceed the bounder's limits.
Result<AcquiredTables> acquire_tables(const scene::Scene& scene, const TableRequest& request);

}  // namespace caustics::cli

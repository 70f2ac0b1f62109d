// SPDX-License-Identifier: Apache-2.0
#include "client/cli/render_tables.h"

#include <chrono>

#include "common/bounds/table_compute.h"

namespace caustics::cli {

Result<AcquiredTables> acquire_tables(const scene::Scene& scene, const TableRequest& request) {
    if (request.server)
        return fail(ErrorCode::invalid_argument,
                    "--server " + *request.server +
                        ": the cache service is not available yet; omit --server to "
                        "compute the tables in-process");
    const auto start = std::chrono::steady_clock::now();
    bounds::ComputeOptions options;
    options.threads = request.threads;
    options.progress = request.progress;
    CAUSTICS_TRY_ASSIGN(bounds::ComputeResult computed, bounds::compute_tables(scene, options));
    AcquiredTables out;
    out.tables = std::move(computed.tables);
    out.warnings = std::move(computed.skipped);
    out.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace caustics::cli

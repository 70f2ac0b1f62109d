// SPDX-License-Identifier: Apache-2.0
// The worker's table acquisition over a CacheClient (DESIGN.md §2): with the keys and
// mesh hashes computed locally, ask for each table's state, upload only the meshes the
// server lacks (and only for tables it does not have), request the precomputes, follow
// their progress, then stream every table in bands.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "client/net/cache_client.h"
#include "client/net/table_spec.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::net {

struct FetchOptions {
    bool progress = true;                          // progress bars on a terminal (stderr)
    std::function<void(const std::string&)> note;  // one line per event; may be empty
    // When set: asked first for each table computed for this fetch; a table it returns
    // is used instead of streaming the stored copy (the embedded service's
    // take_computed: the same table, not encoded and decoded again).
    std::function<std::optional<table::Table>(const table::TableKey&)> computed_here;
};

// What an acquisition did.
struct FetchReport {
    std::size_t tables = 0;           // tables fetched
    std::size_t hits = 0;             // complete when requested
    std::size_t computed = 0;         // computed by a job this worker waited for
    std::size_t coalesced = 0;        // of those, jobs another request had started
    std::size_t meshes_checked = 0;   // meshes asked about (HasMeshes)
    std::size_t meshes_uploaded = 0;  // uploads done (missing on the server)
    std::uint64_t upload_bytes = 0;   // canonical mesh bytes sent
    std::uint64_t table_bytes = 0;    // serialized table bytes received
    std::size_t handed_over = 0;      // computed tables taken from computed_here
    std::uint64_t stream_resumes = 0; // table streams resumed at a later band
    double seconds = 0.0;             // the whole acquisition, wall time
    double wait_seconds = 0.0;        // waiting for precompute jobs
    double fetch_seconds = 0.0;       // streaming tables
};

// Returns the tables of `requests.tables`, in that order, fetched through `client`.
// Each table's key and tuple space are checked against the request, and its header's
// light and receiver indices are set to the request's (the server stores those of the
// first requester; they are not part of the key). Fails with the client's error (an
// io_error on timeouts or connection failures, after which client.failed() is true),
// or invalid_argument when a job fails or a table does not match its request.
Result<std::vector<table::Table>> fetch_scene_tables(CacheClient& client,
                                                     const SceneRequests& requests,
                                                     const FetchOptions& options,
                                                     FetchReport* report);

// Returns `table` with its header's light and receiver set to those of `request`
// (unchanged when they already match), or invalid_argument when its key or tuple space
// (object ids and triangle counts) differ from the request's.
Result<table::Table> adopt_table(table::Table table, const bounds::TablePlan& request);

}  // namespace caustics::net

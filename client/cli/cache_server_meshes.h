// SPDX-License-Identifier: Apache-2.0
// The CLI rows (cache_model.h) `caustics-cache --server` builds from caustics.v1 replies
// (AdminClient),
// so that every command prints over the server what it prints offline on the DB file:
// table rows (TableInfo), mesh rows (ListMeshes, EvictTables' evicted_meshes) and the
// report of an age-based eviction. Also the server backend's opener with a token.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "client/cli/cache_backend.h"
#include "client/net/admin_client.h"
#include "client/cli/cache_model.h"

namespace caustics::cli {

// Returns the row a TableInfo describes (times in unix seconds).
TableRow table_row_of(const net::RemoteTableRecord& remote);

// Returns the row a MeshInfo describes (created_at in unix seconds).
MeshRow mesh_row_of(const net::RemoteMeshRecord& remote);

// Returns what evict_older_than removed, from EvictTables' answer: the evicted tables'
// rows taken from `before` (a listing made just before the call; a table stored after it
// has only its key), the meshes and the bytes as the server sent them.
EvictReport evict_report_of(const net::RemoteEvictResult& evicted,
                                   const std::vector<TableRow>& before);

// Connects to a live caustics-server at HOST:PORT as open_server_backend does, sending
// `token` (unless empty) as "authorization: Bearer <token>" on every call. Fails as
// open_server_backend.
Result<std::unique_ptr<CacheBackend>> open_server_backend(const std::string& address,
                                                          const std::string& token);

} // namespace caustics::cli

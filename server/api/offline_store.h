// SPDX-License-Identifier: Apache-2.0
// The server's public API for reading (and evicting from) a cache DB file offline, with
// no server running (`caustics-cache --db`, `caustics-cache jobs`). It hands out the store
// interface (server/store/store.h: plain records, no SQLite) and the DB's process lock
// (server/store/db_lock.h: store::DbLock, to judge and drop stale jobs); clients include
// only server/api/ headers (.ci/check_includes.py).
#pragma once

#include <filesystem>
#include <memory>

#include "common/util/result.h"
#include "server/store/db_lock.h"
#include "server/store/store.h"

namespace caustics::server_api {

// Opens the DB file at `path`; never creates it. `writable` = false opens it read-only
// (SQLITE_OPEN_READONLY: nothing written or migrated); writable opens an existing file
// read-write (for evictions). Fails not_found for a missing file, io_error when it
// cannot be opened, invalid_argument when its schema is newer than this program's.
Result<std::unique_ptr<store::Store>> open_offline_store(const std::filesystem::path& path,
                                                         bool writable);

}  // namespace caustics::server_api

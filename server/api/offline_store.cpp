// SPDX-License-Identifier: Apache-2.0
#include "server/api/offline_store.h"

#include "server/store/sqlite_store.h"

namespace caustics::server_api {

Result<std::unique_ptr<store::Store>> open_offline_store(const std::filesystem::path& path,
                                                         bool writable) {
    store::OpenOptions options;
    options.read_only = !writable;
    options.create = false;  // inspecting never creates a DB
    CAUSTICS_TRY_ASSIGN(auto db, store::SqliteStore::open(path, options));
    return std::unique_ptr<store::Store>(std::move(db));
}

}  // namespace caustics::server_api

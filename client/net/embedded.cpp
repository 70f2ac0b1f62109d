// SPDX-License-Identifier: Apache-2.0
#include "client/net/embedded.h"

#include <chrono>
#include <cstdlib>
#include <optional>
#include <system_error>

#include <grpcpp/grpcpp.h>

#include "server/service/cache_core.h"
#include "server/service/service_host.h"
#include "server/store/db_lock.h"
#include "server/store/sqlite_store.h"

namespace caustics::net {

// Declared in destruction order: the host stops first, then the scheduler (inside the
// core) waits for its jobs, then the store closes, then the DB lock is released.
struct EmbeddedService::State {
    std::filesystem::path db_path;
    std::optional<store::DbLock> lock;  // shared: renders share a DB, a server excludes
    std::unique_ptr<store::SqliteStore> store;
    std::unique_ptr<service::CacheCore> core;
    std::unique_ptr<service::ServiceHost> host;
};

EmbeddedService::EmbeddedService(std::unique_ptr<State> state) : m_state(std::move(state)) {}

EmbeddedService::~EmbeddedService() {
    if (m_state && m_state->host)
        m_state->host->shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
}

Result<std::unique_ptr<EmbeddedService>> EmbeddedService::start(
    const EmbeddedOptions& options) {
    auto state = std::make_unique<State>();
    if (options.db_path.empty()) {
        CAUSTICS_TRY_ASSIGN(state->db_path, default_cache_db());
    } else {
        state->db_path = options.db_path;
    }
    const std::filesystem::path folder = state->db_path.parent_path();
    std::error_code ec;
    if (!folder.empty() && !std::filesystem::exists(folder, ec)) {
        std::filesystem::create_directories(folder, ec);
        if (ec)
            return fail(ErrorCode::io_error, "cache folder " + folder.string() +
                                                 ": cannot create it: " + ec.message());
    }
    // Shared with other embedded renders; refused while a caustics-server holds the file
    // (the caller falls back or fails, render_tables.cpp).
    auto lock = store::DbLock::acquire(state->db_path, store::LockMode::shared);
    if (!lock)
        return fail(lock.error().code, lock.error().message +
                                           "; render through it with --server, or pick "
                                           "another --cache-db");
    state->lock.emplace(std::move(*lock));
    store::OpenOptions open;
    open.create = true;
    CAUSTICS_TRY_ASSIGN(state->store, store::SqliteStore::open(state->db_path, open));
    service::CoreOptions core_options;
    core_options.scheduler.threads = options.threads;
    core_options.scheduler.max_jobs = std::max(1, options.max_jobs);
    core_options.scheduler.producer = "caustics-render (embedded)";
    core_options.scheduler.heartbeat = options.heartbeat;
    core_options.scheduler.heartbeat_interval = options.heartbeat_interval;
    // No recover(): the DB's unfinished jobs belong to other renders (live, or killed:
    // stale until `caustics-cache jobs --drop --stale`), never run or waited for here.
    state->core = std::make_unique<service::CacheCore>(*state->store, core_options);
    service::HostOptions host_options;
    host_options.listen = options.listen;
    CAUSTICS_TRY_ASSIGN(state->host, service::ServiceHost::start(*state->core, host_options));
    return std::unique_ptr<EmbeddedService>(new EmbeddedService(std::move(state)));
}

std::shared_ptr<grpc::Channel> EmbeddedService::channel() {
    return m_state->host->in_process_channel();
}

std::unique_ptr<CacheClient> EmbeddedService::client(ClientOptions options) {
    return std::make_unique<CacheClient>(channel(), "embedded:" + m_state->db_path.string(),
                                         std::move(options),
                                         CacheClient::Transport::in_process);
}

int EmbeddedService::port() const { return m_state->host->port(); }

const std::filesystem::path& EmbeddedService::db_path() const { return m_state->db_path; }

Result<std::filesystem::path> default_cache_db() {
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
        const std::filesystem::path base(xdg);
        if (base.is_absolute())
            return base / "caustics" / "cache.db";
    }
    if (const char* home = std::getenv("HOME"); home && *home) {
        const std::filesystem::path base(home);
        if (base.is_absolute())
            return base / ".cache" / "caustics" / "cache.db";
    }
    return fail(ErrorCode::invalid_argument,
                "no cache folder: neither XDG_CACHE_HOME nor HOME is an absolute path; "
                "pass --cache-db PATH");
}

}  // namespace caustics::net

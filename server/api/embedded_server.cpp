// SPDX-License-Identifier: Apache-2.0
#include "server/api/embedded_server.h"

#include <algorithm>
#include <chrono>
#include <deque>
#include <mutex>
#include <optional>
#include <system_error>

#include <grpcpp/grpcpp.h>

#include "server/service/cache_core.h"
#include "server/service/service_host.h"
#include "server/store/db_lock.h"
#include "server/store/sqlite_store.h"

namespace caustics::server_api {

// Declared in destruction order: the host stops first, then the scheduler (inside the
// core) waits for its jobs, then the store closes, then the DB lock is released.
struct EmbeddedServer::State {
    // Computed tables kept for take_computed (hand_over_computed), oldest first.
    struct HandOver {
        std::mutex mutex;
        std::deque<table::Table> tables;
        std::size_t bytes = 0;
    };
    HandOver hand_over;
    std::filesystem::path db_path;
    std::optional<store::DbLock> lock;  // shared: renders share a DB, a server excludes
    std::unique_ptr<store::SqliteStore> store;
    std::unique_ptr<service::CacheCore> core;
    std::unique_ptr<service::ServiceHost> host;
};

EmbeddedServer::EmbeddedServer(std::unique_ptr<State> state) : m_state(std::move(state)) {}

EmbeddedServer::~EmbeddedServer() {
    if (m_state && m_state->host)
        m_state->host->shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
}

Result<std::unique_ptr<EmbeddedServer>> EmbeddedServer::start(
    const EmbeddedServerOptions& options) {
    auto state = std::make_unique<State>();
    state->db_path = options.db_path;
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
    core_options.scheduler.producer = options.producer;
    core_options.scheduler.heartbeat = options.heartbeat;
    core_options.scheduler.heartbeat_interval = options.heartbeat_interval;
    if (options.hand_over_computed) {
        State::HandOver* hand_over = &state->hand_over;  // outlives the scheduler
        core_options.scheduler.on_stored = [hand_over](table::Table&& table) {
            std::lock_guard guard(hand_over->mutex);
            hand_over->bytes += table.bytes();
            hand_over->tables.push_back(std::move(table));
            while (hand_over->bytes > k_hand_over_bytes && !hand_over->tables.empty()) {
                hand_over->bytes -= hand_over->tables.front().bytes();
                hand_over->tables.pop_front();
            }
        };
    }
    // No recover(): the DB's unfinished jobs belong to other renders (live, or killed:
    // stale until `caustics-cache jobs --drop --stale`), never run or waited for here.
    state->core = std::make_unique<service::CacheCore>(*state->store, core_options);
    service::HostOptions host_options;
    host_options.listen = options.listen;
    CAUSTICS_TRY_ASSIGN(state->host, service::ServiceHost::start(*state->core, host_options));
    return std::unique_ptr<EmbeddedServer>(new EmbeddedServer(std::move(state)));
}

std::shared_ptr<grpc::Channel> EmbeddedServer::in_process_channel() {
    return m_state->host->in_process_channel();
}

int EmbeddedServer::port() const { return m_state->host->port(); }

const std::filesystem::path& EmbeddedServer::db_path() const { return m_state->db_path; }

std::optional<table::Table> EmbeddedServer::take_computed(const table::TableKey& key) {
    State::HandOver& h = m_state->hand_over;
    std::lock_guard lock(h.mutex);
    for (auto it = h.tables.begin(); it != h.tables.end(); ++it) {
        if (it->header().key != key)
            continue;
        std::optional<table::Table> out(std::move(*it));
        h.bytes -= out->bytes();
        h.tables.erase(it);
        return out;
    }
    return std::nullopt;
}

}  // namespace caustics::server_api

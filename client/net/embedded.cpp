// SPDX-License-Identifier: Apache-2.0
#include "client/net/embedded.h"

#include <cstdlib>

#include "server/api/embedded_server.h"

namespace caustics::net {

struct EmbeddedService::State {
    std::unique_ptr<server_api::EmbeddedServer> server;
};

EmbeddedService::EmbeddedService(std::unique_ptr<State> state) : m_state(std::move(state)) {}

EmbeddedService::~EmbeddedService() = default;

Result<std::unique_ptr<EmbeddedService>> EmbeddedService::start(
    const EmbeddedOptions& options) {
    server_api::EmbeddedServerOptions server;
    if (options.db_path.empty()) {
        CAUSTICS_TRY_ASSIGN(server.db_path, default_cache_db());
    } else {
        server.db_path = options.db_path;
    }
    server.threads = options.threads;
    server.max_jobs = options.max_jobs;
    server.listen = options.listen;
    server.heartbeat = options.heartbeat;
    server.heartbeat_interval = options.heartbeat_interval;
    server.hand_over_computed = options.hand_over_computed;
    auto state = std::make_unique<State>();
    CAUSTICS_TRY_ASSIGN(state->server, server_api::EmbeddedServer::start(server));
    return std::unique_ptr<EmbeddedService>(new EmbeddedService(std::move(state)));
}

std::shared_ptr<grpc::Channel> EmbeddedService::channel() {
    return m_state->server->in_process_channel();
}

std::unique_ptr<CacheClient> EmbeddedService::client(ClientOptions options) {
    return std::make_unique<CacheClient>(channel(), "embedded:" + db_path().string(),
                                         std::move(options),
                                         CacheClient::Transport::in_process);
}

int EmbeddedService::port() const { return m_state->server->port(); }

const std::filesystem::path& EmbeddedService::db_path() const {
    return m_state->server->db_path();
}

std::optional<table::Table> EmbeddedService::take_computed(const table::TableKey& key) {
    return m_state->server->take_computed(key);
}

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

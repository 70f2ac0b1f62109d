// SPDX-License-Identifier: Apache-2.0
// EmbeddedService: the cache service run inside the worker process on a local SQLite
// file (DESIGN.md §2 "embedded default"): the same store, scheduler and gRPC handlers
// as caustics-server (server/api/embedded_server.h, the server's public API for it),
// reached through an in-process channel (no socket), so that one
// command renders a scene with nothing else running and the remote path is the same
// code behind another channel. It can also listen on a loopback port (tests).
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "client/net/cache_client.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace grpc {
class Channel;
}

namespace caustics::net {

struct EmbeddedOptions {
    std::filesystem::path db_path;  // empty: default_cache_db()
    int threads = 0;                // bounder threads per job; 0 = all cores
    int max_jobs = 1;               // jobs running at once
    std::string listen;             // empty: in-process only; e.g. "127.0.0.1:0"
    // When set: gets a line about once per heartbeat_interval per running job ("job 1
    // table 1f2e3d4c: 41% (490/1194 triangles), 1.0 min"), from the job's threads: a
    // sign of life where no progress bar shows (caustics-render -q, or no terminal).
    std::function<void(const std::string&)> heartbeat;
    std::chrono::milliseconds heartbeat_interval{60'000};
    // Keep the tables this service computes for take_computed (a render asking for
    // them gets them without a fetch and decode of the stored copy).
    bool hand_over_computed = false;
};

class EmbeddedService {
  public:
    // Opens (creating the file and its folder when needed) the SQLite store under a
    // shared DB lock (store::DbLock) and starts the service. Runs only the jobs its own
    // clients submit: unfinished job rows of other processes are never run or waited for.
    // Fails io_error when the folder or file cannot be created or opened, when a
    // caustics-server holds the DB (exclusive lock) or the address cannot be bound;
    // invalid_argument when the file's schema is newer than this program's.
    static Result<std::unique_ptr<EmbeddedService>> start(const EmbeddedOptions& options);
    // Stops the service (in-flight calls get 2 s), waits for running jobs, closes the DB.
    ~EmbeddedService();
    EmbeddedService(const EmbeddedService&) = delete;
    EmbeddedService& operator=(const EmbeddedService&) = delete;

    // Returns a new in-process channel to the service.
    std::shared_ptr<grpc::Channel> channel();
    // Returns a client over a new in-process channel; target() reads "embedded:<db>".
    std::unique_ptr<CacheClient> client(ClientOptions options = {});
    // Returns the bound TCP port when `listen` was given, else 0.
    int port() const;
    // Returns the SQLite file in use.
    const std::filesystem::path& db_path() const;
    // With hand_over_computed: returns (and forgets) the table of `key` that this
    // service computed and stored (bit for bit what a fetch decodes), else nullopt.
    std::optional<table::Table> take_computed(const table::TableKey& key);

    // Implementation state (the server_api::EmbeddedServer; embedded.cpp).
    struct State;

  private:
    explicit EmbeddedService(std::unique_ptr<State> state);
    std::unique_ptr<State> m_state;
};

// Returns $XDG_CACHE_HOME/caustics/cache.db, else $HOME/.cache/caustics/cache.db (a
// relative or empty XDG_CACHE_HOME is ignored, as the XDG spec says). Fails
// invalid_argument when neither variable gives an absolute path (pass --cache-db).
Result<std::filesystem::path> default_cache_db();

}  // namespace caustics::net

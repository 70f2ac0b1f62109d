// SPDX-License-Identifier: Apache-2.0
// The server's public API for running it inside another process (DESIGN.md §2 "embedded
// default"): the same store, scheduler and gRPC handlers as caustics-server on a local
// SQLite file, reached through an in-process channel (and optionally a loopback port).
// Clients include only server/api/ headers (.ci/check_includes.py); this one pulls in no
// gRPC, SQLite or service internals.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "common/table/table.h"
#include "common/util/result.h"

namespace grpc {
class Channel;
}

namespace caustics::server_api {

struct EmbeddedServerOptions {
    std::filesystem::path db_path;  // the SQLite file; created (with its folder) if absent
    int threads = 0;                // bounder threads per job; 0 = all cores
    int max_jobs = 1;               // jobs running at once
    std::string producer = "caustics-render (embedded)";  // stored with each table
    std::string listen;             // empty: in-process only; e.g. "127.0.0.1:0"
    // When set: gets a line about once per heartbeat_interval per running job (the
    // scheduler's heartbeat), e.g. for a render with no progress bar.
    std::function<void(const std::string&)> heartbeat;
    std::chrono::milliseconds heartbeat_interval{60'000};
    // Keep each table a job computes (after storing it) for take_computed, up to
    // k_hand_over_bytes in all (the oldest are dropped beyond: fetched as stored then).
    bool hand_over_computed = false;
};

// The most bytes of computed tables an embedded server keeps for take_computed.
inline constexpr std::size_t k_hand_over_bytes = std::size_t{4} << 30;

class EmbeddedServer {
  public:
    // Takes the DB's lock shared (other embedded renders may use the file; a
    // caustics-server holding it refuses), opens (creating the file and its folder when
    // needed) the SQLite store and starts the service. Jobs an earlier run left
    // unfinished are not run here (they belong to other renders, live or killed:
    // `caustics-cache jobs --drop --stale`). Fails io_error when the folder or file
    // cannot be created or opened (or the address not bound), the lock's error (with a
    // hint) while a server holds the file, invalid_argument when the file's schema is
    // newer than this program's.
    static Result<std::unique_ptr<EmbeddedServer>> start(const EmbeddedServerOptions& options);
    // Stops the service (in-flight calls get 2 s), waits for running jobs, closes the DB.
    ~EmbeddedServer();
    EmbeddedServer(const EmbeddedServer&) = delete;
    EmbeddedServer& operator=(const EmbeddedServer&) = delete;

    // Returns a new in-process channel to the service.
    std::shared_ptr<grpc::Channel> in_process_channel();
    // Returns the bound TCP port when `listen` was given, else 0.
    int port() const;
    // Returns the SQLite file in use.
    const std::filesystem::path& db_path() const;
    // With hand_over_computed: returns (and forgets) the table of `key` that a job of
    // this server computed and stored, the same table a fetch would decode from the
    // store, without encoding, storing and decoding it again (issue 16); nullopt when
    // no job here computed it (or it was dropped).
    std::optional<table::Table> take_computed(const table::TableKey& key);

    // Implementation state (store, core, host; embedded_server.cpp).
    struct State;

  private:
    explicit EmbeddedServer(std::unique_ptr<State> state);
    std::unique_ptr<State> m_state;
};

}  // namespace caustics::server_api

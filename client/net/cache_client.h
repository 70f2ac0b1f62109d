// SPDX-License-Identifier: Apache-2.0
// CacheClient: the worker's gRPC client of caustics.v1.CacheService (DESIGN.md §2) with
// deadlines, bounded retries, resume-by-band table streaming, and the "mark the server
// failed" rule of STYLE.md (client errors): after a call that exhausts its retries on a
// timeout or connection failure, every later call fails at once without network traffic.
// No gRPC header is included here; the channel type is only forward-declared.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "client/net/table_spec.h"
#include "common/scene/mesh_hash.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace grpc {
class Channel;
}

namespace caustics::net {

struct ClientOptions {
    std::chrono::milliseconds connect_timeout{5'000};  // wait_connected()
    // How long wait_connected() keeps waiting for gRPC's reconnect attempts after a failed
    // connection attempt (within connect_timeout): one failed attempt is not a dead server
    // (a server still starting, or a spurious connect error: client/net/grpc_channel.h).
    std::chrono::milliseconds connect_retry{1'000};
    std::chrono::milliseconds call_timeout{30'000};    // each unary call attempt
    std::chrono::milliseconds stream_timeout{300'000}; // each StreamTable attempt
    std::chrono::milliseconds watch_timeout{3'600'000};  // each WatchJob attempt
    int max_attempts = 3;       // per call, on UNAVAILABLE or DEADLINE_EXCEEDED (>= 1)
    std::chrono::milliseconds retry_backoff{200};  // doubled after each failed attempt
    std::size_t upload_chunk_bytes = 1u << 20;     // UploadMesh message data size
    std::uint64_t max_table_bytes = 8ull << 30;    // refuse larger announced tables
    std::string token;          // "authorization: Bearer <token>" when not empty
};

// Client-side counters (STYLE.md: server_timeout / server_error).
struct ClientStats {
    std::uint64_t server_timeout = 0;  // attempts that ended DEADLINE_EXCEEDED
    std::uint64_t server_error = 0;    // attempts that ended UNAVAILABLE (connection)
    std::uint64_t retries = 0;         // attempts repeated after one of those
    std::uint64_t meshes_uploaded = 0; // UploadMesh calls that completed
    std::uint64_t upload_bytes = 0;    // canonical mesh bytes sent
    std::uint64_t tables_fetched = 0;  // complete tables received and decoded
    std::uint64_t bands_received = 0;  // TableBand messages accepted
    std::uint64_t stream_resumes = 0;  // StreamTable calls restarted at a later band
    std::uint32_t last_resume_band = 0;  // first_band of the latest resumed call
    std::uint64_t table_bytes = 0;     // serialized table bytes received (band data)
    std::uint64_t wire_bytes = 0;      // TableBand message bytes (protobuf encoding)
};

enum class RemoteTableState { absent, pending, complete, failed };

// GetTableInfo's answer (the subset a worker uses).
struct RemoteTableInfo {
    table::TableKey key{};
    RemoteTableState state = RemoteTableState::absent;
    std::uint64_t entry_count = 0;       // complete only
    std::uint64_t serialized_bytes = 0;  // complete only
    std::uint32_t band_count = 0;        // complete only
    std::uint64_t job_id = 0;            // pending only
    std::string error;                   // failed only
};

// RequestPrecompute's answer.
struct PrecomputeTicket {
    table::TableKey key{};   // the server's key (checked equal to the request's)
    bool complete = false;   // a hit: stream it now
    std::uint64_t job_id = 0;
    bool coalesced = false;  // joined an identical earlier request's job
};

enum class RemoteJobPhase { queued, running, succeeded, failed, interrupted };

// One WatchJob message.
struct JobUpdate {
    RemoteJobPhase phase = RemoteJobPhase::queued;
    std::uint64_t triangles_done = 0;
    std::uint64_t triangles_total = 0;
    double elapsed_ms = 0.0;
    std::uint32_t queue_position = 0;
    std::string error;  // failed only
};

// GetStats' answer: the service's persistent counters.
struct ServerStats {
    std::uint64_t hits = 0;
    std::uint64_t misses = 0;
    std::uint64_t computed = 0;
    std::uint64_t bytes_served = 0;
    std::uint64_t corrupt_entries = 0;
    std::uint64_t tables = 0;
    std::uint64_t meshes = 0;
    std::uint64_t table_bytes = 0;
};

class CacheClient {
  public:
    // How the channel reaches the service: over the network, or in-process (a server's
    // InProcessChannel: always connected, no connectivity state to wait for).
    enum class Transport { network, in_process };

    // A client over `channel`; `target` names it in messages.
    CacheClient(std::shared_ptr<grpc::Channel> channel, std::string target,
                ClientOptions options = {}, Transport transport = Transport::network);
    ~CacheClient();
    CacheClient(const CacheClient&) = delete;
    CacheClient& operator=(const CacheClient&) = delete;

    // Returns a client of HOST:PORT over an insecure channel (no I/O happens yet).
    static std::unique_ptr<CacheClient> connect(const std::string& target,
                                                ClientOptions options = {});

    // Returns success once the channel is connected; io_error ("cannot connect to
    // server T within N ms") otherwise, and marks the server failed.
    Result<void> wait_connected();

    // Returns what the server knows about `key`. Fails io_error on transport errors
    // (after retries), invalid_argument/not_found as the server answered.
    Result<RemoteTableInfo> table_info(const table::TableKey& key);

    // Returns the hashes among `hashes` that the server lacks, in request order.
    Result<std::vector<scene::MeshHash>> missing_meshes(std::span<const scene::MeshHash> hashes);

    // Uploads a mesh's canonical bytes in chunks; returns true when the server already
    // had it. Fails when the server rejects it (invalid_argument, resource limits).
    Result<bool> upload_mesh(const scene::MeshHash& hash, const geometry::Mesh& mesh);

    // Asks for the table of `request`, sending request.key as the expected key; fails
    // invalid_argument (with the server's key description) when the keys differ.
    Result<PrecomputeTicket> request_precompute(const bounds::TablePlan& request);

    // Follows the job of `key` until it ends, calling on_update for every message (may
    // be empty); re-watches by key after a dropped stream. Returns the last update.
    // With `stop`: asked after each update; true ends the watch there (the last update
    // returned may then be of a running job).
    Result<JobUpdate> watch_job(const table::TableKey& key,
                                const std::function<void(const JobUpdate&)>& on_update,
                                const std::function<bool()>& stop = {});

    // Streams the complete table `key` band by band, resuming at the first missing band
    // after a dropped stream, and returns it decoded (table_io checks the end-to-end
    // checksum). Fails not_found when the server has no complete table, io_error when
    // the bands are inconsistent or the bytes do not decode.
    Result<table::Table> fetch_table(const table::TableKey& key,
                                     const std::function<void(std::uint32_t done,
                                                              std::uint32_t total)>& on_band = {});

    // Returns the server's counters.
    Result<ServerStats> server_stats();

    // True once a call failed on a timeout or connection failure after its retries.
    bool failed() const;
    // Returns the client-side counters so far.
    ClientStats stats() const;
    // Returns the target given at construction (for messages).
    const std::string& target() const;

    // Implementation state (stub, options, counters, retry rule; client_impl.h).
    struct Impl;

  private:
    std::unique_ptr<Impl> m_impl;
};

}  // namespace caustics::net

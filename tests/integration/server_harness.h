// SPDX-License-Identifier: Apache-2.0
// Test harness for the caustics-server integration tests: a real server (in-process on an
// ephemeral 127.0.0.1 port, or the caustics-server binary as a child process) over a real
// SQLite file in a temp dir, and helpers that drive it through the generated caustics.v1
// stubs directly (no client library in between).
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "caustics/v1/cache_service.grpc.pb.h"
#include "common/bounds/table_plan.h"
#include "common/scene/scene.h"
#include "common/table/table.h"
#include "server/service/cache_core.h"
#include "server/service/service_host.h"
#include "server/store/sqlite_store.h"

namespace caustics::testing {

namespace v1 = ::caustics::v1;
using Stub = v1::CacheService::Stub;

// A fresh directory under $TMPDIR (or /tmp), removed with everything in it.
class TempDir {
  public:
    TempDir();
    ~TempDir();
    const std::filesystem::path& path() const { return m_path; }

  private:
    std::filesystem::path m_path;
};

// Returns a scene with one conductor mesh from the test meshes (CAUSTICS_TEST_MESHES, tests/data/meshes)
// over a 12 x 12 wall receiver at z = 3, light at (0.3, -0.5, 1.5), chain R only.
std::string mirror_scene_json(const std::string& mesh, int res, double min_box);
// Returns the parsed scene (meshes resolve against CAUSTICS_TEST_MESHES); asserts.
scene::Scene load_scene_json(const std::string& json);

// Returns the plan of the (chain, light 0, receiver 0) table of `scene` as the worker
// makes it (net::scene_requests); throws when the scene has no such table.
bounds::TablePlan plan_of(const scene::Scene& scene, scene::Chain chain);
// Returns the same as a caustics.v1.PrecomputeSpec, encoded as the worker encodes it
// (proto/codec, CacheClient::request_precompute's encoder).
v1::PrecomputeSpec spec_of(const scene::Scene& scene, scene::Chain chain);
// Returns bounds::compute_table on the full scene in this process (the reference).
table::Table local_table(const scene::Scene& scene, scene::Chain chain);

// Returns a client context with a deadline `seconds` from now.
std::unique_ptr<grpc::ClientContext> context(double seconds = 60.0);
// Returns a stub on a new channel to 127.0.0.1:port (each call: a separate client).
std::unique_ptr<Stub> connect(int port);

// caustics-server's pieces in this process, listening on 127.0.0.1:0, on the store
// `db` opened with `store_options` (e.g. a test clock).
class InProcessServer {
  public:
    explicit InProcessServer(const std::filesystem::path& db,
                             service::CoreOptions core_options = {},
                             service::HostOptions host_options = {},
                             store::OpenOptions store_options = {});
    ~InProcessServer();
    int port() const { return m_host->port(); }
    std::unique_ptr<Stub> stub() const { return connect(port()); }
    service::CacheCore& core() { return *m_core; }

  private:
    std::unique_ptr<store::SqliteStore> m_store;
    std::unique_ptr<service::CacheCore> m_core;
    std::unique_ptr<service::ServiceHost> m_host;
};

// The caustics-server binary (CAUSTICS_SERVER_BINARY) as a child process on
// 127.0.0.1:`port` (0: an ephemeral one; a restart may pass the previous port()); its
// stderr goes to `log_path()`.
class ChildServer {
  public:
    ChildServer(const std::filesystem::path& dir, const std::filesystem::path& db,
                std::vector<std::string> extra_args = {}, int port = 0);
    // Kills it (SIGKILL) if it still runs.
    ~ChildServer();
    int port() const { return m_port; }
    std::unique_ptr<Stub> stub() const { return connect(m_port); }
    // Sends `sig` and returns the exit status (waitpid's status word).
    int stop(int sig);
    std::filesystem::path log_path() const { return m_log; }
    std::string log() const;

  private:
    pid_t m_pid = -1;
    int m_port = 0;
    std::filesystem::path m_log;
};

// Uploads the canonical bytes of `mesh` in `chunk`-byte messages.
grpc::Status upload_mesh(Stub& stub, const geometry::Mesh& mesh, std::size_t chunk = 1 << 20,
                         v1::UploadMeshResponse* response = nullptr);
// HasMeshes for the slice's meshes, then uploads the missing ones; returns how many were
// uploaded (asserts on failures).
int upload_missing(Stub& stub, const scene::Scene& scene, scene::Chain chain);
// Returns GetStats (asserts OK).
v1::GetStatsResponse stats(Stub& stub);
// RequestPrecompute of `spec`.
grpc::Status request(Stub& stub, const v1::PrecomputeSpec& spec,
                     v1::RequestPrecomputeResponse* response);
// Watches the job of `table_key` until a terminal state; returns every message.
std::vector<v1::JobProgress> watch(Stub& stub, const std::string& table_key);
// StreamTable from `first_band` (an inspection read when `inspect`); appends the bands'
// data to `bytes` and their headers (data cleared) to `bands` when given.
grpc::Status fetch(Stub& stub, const std::string& table_key, std::vector<std::uint8_t>* bytes,
                   std::uint32_t first_band = 0, std::vector<v1::TableBand>* bands = nullptr,
                   bool inspect = false);
// Uploads, requests, watches and fetches the (chain) table of `scene`; asserts each step
// and returns the serialized table.
std::vector<std::uint8_t> obtain_table(Stub& stub, const scene::Scene& scene,
                                       scene::Chain chain);

}  // namespace caustics::testing

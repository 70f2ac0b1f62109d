// SPDX-License-Identifier: Apache-2.0
// ServiceHost: a running gRPC server with the CacheService, the grpc.health.v1 health
// service and server reflection, on a listening address and/or in-process channels
// (embedded mode: caustics-render without --server uses the same service in-process).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "common/util/result.h"
#include "server/service/cache_core.h"

namespace grpc {
class Channel;
class Server;
}  // namespace grpc

namespace caustics::service {

class CacheServiceImpl;
struct ServiceLimits;

struct HostOptions {
    // gRPC address ("127.0.0.1:50051", "127.0.0.1:0" = ephemeral port, "unix:/path");
    // empty = no listener (in-process channels only). The policy on which addresses are
    // allowed is the caller's (config::check_listen_policy).
    std::string listen = "127.0.0.1:50051";
    // Largest message the server accepts (gRPC receive limit).
    int max_message_bytes = 4 << 20;
    // Largest upload, in canonical mesh bytes.
    std::uint64_t max_mesh_bytes = std::uint64_t{256} << 20;
    // Shared secret required in "authorization: Bearer <token>"; empty = none.
    std::string token;
    // A connection with no call for this long is closed (GOAWAY; clients reconnect on
    // their next call): GRPC_ARG_MAX_CONNECTION_IDLE_MS. 0 = never.
    int max_idle_ms = 10 * 60 * 1000;
    // Keepalive pings to each client this often, a peer silent this long after a ping is
    // dropped (half-open connections, even during a long WatchJob stream).
    int keepalive_ms = 2 * 60 * 1000;
    int keepalive_timeout_ms = 20 * 1000;
};

class ServiceHost {
  public:
    // Builds and starts the server over `core` (which must outlive it). The port is bound
    // without SO_REUSEPORT, so an address another process listens on fails. Fails
    // io_error when the address cannot be bound ("address in use").
    static Result<std::unique_ptr<ServiceHost>> start(CacheCore& core,
                                                      const HostOptions& options);
    // Shuts down (deadline now) if still running.
    ~ServiceHost();
    ServiceHost(const ServiceHost&) = delete;
    ServiceHost& operator=(const ServiceHost&) = delete;

    // Returns the bound TCP port (the ephemeral one for ":0"), or 0 for unix sockets and
    // in-process-only hosts.
    int port() const { return m_port; }
    // Returns a channel to this server that bypasses the network.
    std::shared_ptr<grpc::Channel> in_process_channel();
    // Stops accepting calls (health turns NOT_SERVING), lets in-flight calls finish until
    // `deadline`, then cancels the rest. Idempotent.
    void shutdown(std::chrono::system_clock::time_point deadline);

  private:
    ServiceHost() = default;

    std::unique_ptr<CacheServiceImpl> m_service;
    std::unique_ptr<grpc::Server> m_server;
    int m_port = 0;
    bool m_stopped = false;
};

}  // namespace caustics::service

// SPDX-License-Identifier: Apache-2.0
#include "server/service/service_host.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include "server/service/cache_service.h"

namespace caustics::service {

Result<std::unique_ptr<ServiceHost>> ServiceHost::start(CacheCore& core,
                                                        const HostOptions& options) {
    std::unique_ptr<ServiceHost> host(new ServiceHost());
    host->m_service = std::make_unique<CacheServiceImpl>(
        core, ServiceLimits{options.max_mesh_bytes, options.token});
    // Both are process-wide switches read when a server is built.
    grpc::EnableDefaultHealthCheckService(true);
    grpc::reflection::InitProtoReflectionServerBuilderPlugin();
    grpc::ServerBuilder builder;
    int port = 0;
    if (!options.listen.empty())
        builder.AddListeningPort(options.listen, grpc::InsecureServerCredentials(), &port);
    builder.SetMaxReceiveMessageSize(options.max_message_bytes);
    // gRPC sets SO_REUSEPORT by default: a second server on a busy port would then start
    // and the kernel would split the connections between the two (issue 14.2).
    builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
    if (options.max_idle_ms > 0)
        builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_IDLE_MS, options.max_idle_ms);
    builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, options.keepalive_ms);
    builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, options.keepalive_timeout_ms);
    builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
    builder.RegisterService(host->m_service.get());
    host->m_server = builder.BuildAndStart();
    if (!host->m_server || (!options.listen.empty() && port == 0))
        return fail(ErrorCode::io_error, "cannot listen on " + options.listen +
                                             ": address in use (or not an address of this "
                                             "machine)");
    host->m_port = options.listen.rfind("unix:", 0) == 0 ? 0 : port;
    return host;
}

ServiceHost::~ServiceHost() { shutdown(std::chrono::system_clock::now()); }

std::shared_ptr<grpc::Channel> ServiceHost::in_process_channel() {
    return m_server->InProcessChannel(grpc::ChannelArguments());
}

void ServiceHost::shutdown(std::chrono::system_clock::time_point deadline) {
    if (m_stopped || !m_server)
        return;
    m_stopped = true;
    m_server->Shutdown(deadline);
    m_server->Wait();
}

}  // namespace caustics::service

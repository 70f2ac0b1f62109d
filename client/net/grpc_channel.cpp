// SPDX-License-Identifier: Apache-2.0
#include "client/net/grpc_channel.h"

#include <cerrno>
#include <mutex>
#include <string>

#include <absl/base/internal/sysinfo.h>
#include <grpcpp/grpcpp.h>

namespace caustics::net {

void prepare_grpc_client() {
    static std::once_flag once;
    std::call_once(once, [] {
        const int saved = errno;
        // absl's once-per-process CPU frequency probe (the file read of grpc_channel.h).
        static_cast<void>(absl::base_internal::NominalCPUFrequency());
        errno = saved;
    });
}

std::shared_ptr<grpc::Channel> insecure_channel(const std::string& target,
                                                const grpc::ChannelArguments& args) {
    prepare_grpc_client();
    grpc::ChannelArguments with_backoff = args;
    grpc_channel_args c_args = args.c_channel_args();
    auto has = [&](const char* key) {
        for (std::size_t i = 0; i < c_args.num_args; ++i)
            if (std::string(c_args.args[i].key) == key)
                return true;
        return false;
    };
    if (!has(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS))
        with_backoff.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
    if (!has(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS))
        with_backoff.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2'000);
    return grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(),
                                     with_backoff);
}

}  // namespace caustics::net

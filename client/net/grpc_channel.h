// SPDX-License-Identifier: Apache-2.0
// The one way this project opens a gRPC client channel over TCP, so that every client
// (workers, caustics-cache, the tests' raw stubs) gets the connect-path workaround below.
//
// Why (issue 14, the "failed to connect to all addresses ... No such file or directory"
// flake): gRPC 1.51 (Debian 12) reads errno after connect() only once it has created the
// fd object (tcp_client_posix.cc, fixed upstream in grpc/grpc#35064); creating it can block
// on a contended absl::Mutex, and the first such block in a process runs absl's lazy CPU
// frequency probe, which opens /sys/devices/system/cpu/cpu0/tsc_freq_khz and leaves ENOENT
// in errno on kernels without that file. The connection is then reported failed
// ("connect: No such file or directory"). Running the probe before any channel exists
// takes it out of that window.
#pragma once

#include <memory>
#include <string>

namespace grpc {
class Channel;
class ChannelArguments;
}  // namespace grpc

namespace caustics::net {

// Runs the process-wide lazy initializations that would otherwise run inside gRPC's
// connect path (see above); once per process, thread-safe, errno preserved.
void prepare_grpc_client();

// Returns an insecure channel to `target` with `args`, after prepare_grpc_client(). Its
// reconnect backoff starts at 100 ms and grows to 2 s (gRPC: 1 s to 120 s), so a client
// finds a restarted server soon; `args` may override both.
std::shared_ptr<grpc::Channel> insecure_channel(const std::string& target,
                                                const grpc::ChannelArguments& args);

}  // namespace caustics::net

// SPDX-License-Identifier: Apache-2.0
// CacheClient::Impl: the stub, the options, the counters and the retry rule shared by
// cache_client.cpp and cache_stream.cpp (internal to client/net).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "caustics/v1/cache_service.grpc.pb.h"
#include "client/net/cache_client.h"
#include "client/net/proto_convert.h"

namespace caustics::net {

// The generated client stub; its unary methods are what Impl::unary runs.
using CacheStub = v1::CacheService::Stub;

struct CacheClient::Impl {
    Impl(std::shared_ptr<grpc::Channel> channel, std::string target, ClientOptions options)
        : m_channel(std::move(channel)), m_stub(v1::CacheService::NewStub(m_channel)),
          m_target(std::move(target)), m_options(std::move(options)) {}

    // Returns "server T: WHAT: " for messages.
    std::string prefix(const char* what) const {
        return "server " + m_target + ": " + what + ": ";
    }

    // Returns success when the channel reaches READY within connect_timeout. After a
    // failed connection attempt (refused, unreachable, bad address) it waits at most
    // connect_retry more for gRPC's reconnect attempts (grpc_channel.h: every 100 ms at
    // first), so a dead server fails fast but one failed attempt is survived. Either
    // failure marks the server failed.
    Result<void> wait_connected() {
        if (m_failed.load())
            return fail(ErrorCode::io_error,
                        "server " + m_target + ": marked failed earlier in this job");
        if (m_in_process)
            return {};
        const auto deadline = std::chrono::system_clock::now() + m_options.connect_timeout;
        auto give_up = deadline;
        grpc_connectivity_state state = m_channel->GetState(true);
        std::string why;
        while (state != GRPC_CHANNEL_READY) {
            // pick_first keeps TRANSIENT_FAILURE (sticky) while it retries: no state
            // change until READY, so the retry window is a time, not a count.
            if (state == GRPC_CHANNEL_TRANSIENT_FAILURE && give_up == deadline)
                give_up = std::min(deadline, std::chrono::system_clock::now() +
                                                 m_options.connect_retry);
            if (state == GRPC_CHANNEL_SHUTDOWN ||
                !m_channel->WaitForStateChange(state, give_up)) {
                why = state == GRPC_CHANNEL_TRANSIENT_FAILURE || state == GRPC_CHANNEL_SHUTDOWN
                          ? ": the connection failed (nothing listening there, or unreachable)"
                          : " within " + std::to_string(m_options.connect_timeout.count()) +
                                " ms";
                break;
            }
            state = m_channel->GetState(true);
        }
        if (state == GRPC_CHANNEL_READY)
            return {};
        m_failed.store(true);
        {
            std::lock_guard lock(m_mutex);
            ++m_stats.server_error;
        }
        return fail(ErrorCode::io_error, "cannot connect to server " + m_target + why);
    }

    // Sets the deadline and the token metadata of one attempt.
    void prepare(grpc::ClientContext& ctx, std::chrono::milliseconds timeout) const {
        ctx.set_deadline(std::chrono::system_clock::now() + timeout);
        if (!m_options.token.empty())
            ctx.AddMetadata("authorization", "Bearer " + m_options.token);
    }

    static bool is_transport_failure(grpc::StatusCode code) {
        return code == grpc::StatusCode::UNAVAILABLE ||
               code == grpc::StatusCode::DEADLINE_EXCEEDED;
    }

    // Returns the Error for a final non-OK status of call `what`.
    Error to_error(const char* what, const grpc::Status& status, int attempts) const {
        ErrorCode code = ErrorCode::io_error;
        switch (status.error_code()) {
        case grpc::StatusCode::INVALID_ARGUMENT:
        case grpc::StatusCode::OUT_OF_RANGE:
        case grpc::StatusCode::FAILED_PRECONDITION: code = ErrorCode::invalid_argument; break;
        case grpc::StatusCode::NOT_FOUND: code = ErrorCode::not_found; break;
        case grpc::StatusCode::INTERNAL:
        case grpc::StatusCode::UNKNOWN: code = ErrorCode::internal; break;
        default: break;
        }
        std::string message = prefix(what) + status_code_name(status.error_code());
        if (!status.error_message().empty())
            message += ": " + status.error_message();
        if (attempts > 1)
            message += " (after " + std::to_string(attempts) + " attempts)";
        return Error{code, std::move(message)};
    }

    // Runs call(ctx, progressed) with a fresh context per attempt until it returns OK
    // or a status that is not a transport failure. Transport failures (UNAVAILABLE,
    // DEADLINE_EXCEEDED) are counted and retried up to max_attempts times in a row (an
    // attempt that set `progressed` restarts the count), each retry after a backoff
    // and a wait for the channel to reconnect. When they run out the server is marked
    // failed. UNAUTHENTICATED also marks it failed (no call can succeed).
    template <typename Call>
    Result<void> with_retries(const char* what, std::chrono::milliseconds timeout,
                              Call&& call) {
        auto backoff = m_options.retry_backoff;
        int failures = 0;
        int attempts = 0;
        for (;;) {
            if (m_failed.load())
                return fail(ErrorCode::io_error, prefix(what) +
                                                     "server marked failed earlier in this "
                                                     "job (timeout or connection failure)");
            grpc::ClientContext ctx;
            prepare(ctx, timeout);
            bool progressed = false;
            ++attempts;
            const grpc::Status status = call(ctx, progressed);
            if (status.ok())
                return {};
            const grpc::StatusCode code = status.error_code();
            if (code == grpc::StatusCode::UNAUTHENTICATED)
                m_failed.store(true);
            if (!is_transport_failure(code))
                return tl::unexpected(to_error(what, status, attempts));
            {
                std::lock_guard lock(m_mutex);
                if (code == grpc::StatusCode::DEADLINE_EXCEEDED)
                    ++m_stats.server_timeout;
                else
                    ++m_stats.server_error;
            }
            if (progressed) {
                failures = 0;
                backoff = m_options.retry_backoff;
            }
            if (++failures >= std::max(1, m_options.max_attempts)) {
                m_failed.store(true);
                return tl::unexpected(to_error(what, status, attempts));
            }
            {
                std::lock_guard lock(m_mutex);
                ++m_stats.retries;
            }
            std::this_thread::sleep_for(backoff);
            backoff *= 2;
            // Give a dropped connection the chance to come back before the next attempt
            // (its reconnect backoff: grpc_channel.h); a dead server fails the attempt.
            if (!m_in_process)
                m_channel->WaitForConnected(std::chrono::system_clock::now() +
                                            m_options.connect_timeout);
        }
    }

    // Runs the unary stub method `rpc` (e.g. &CacheStub::GetStats) on
    // `request` under call_timeout and the retry rule above; `reply` holds the answer of
    // the last attempt. Fails as with_retries.
    template <typename Request, typename Reply>
    Result<void> unary(const char* what,
                       grpc::Status (CacheStub::*rpc)(grpc::ClientContext*, const Request&,
                                                      Reply*),
                       const Request& request, Reply* reply) {
        return with_retries(what, m_options.call_timeout,
                            [&](grpc::ClientContext& ctx, bool&) {
                                return (m_stub.get()->*rpc)(&ctx, request, reply);
                            });
    }

    std::shared_ptr<grpc::Channel> m_channel;
    std::unique_ptr<CacheStub> m_stub;
    std::string m_target;
    ClientOptions m_options;
    bool m_in_process = false;  // an InProcessChannel (no connectivity API)
    std::atomic<bool> m_failed{false};
    mutable std::mutex m_mutex;  // guards m_stats
    ClientStats m_stats;
};

// Streams the table `key` (StreamTable; an inspection read, which records no use, when
// `inspect`), reassembled by BandAssembly (key, order and size checked) and resumed at
// the first missing band after a dropped stream, under the retry rule; on_band(done,
// total) after each band. Fails as with_retries, DATA_LOSS (io_error, no retry) for
// bands that do not fit, io_error for a table that does not decode or has another key.
// Defined in cache_stream.cpp.
Result<table::Table> stream_table(CacheClient::Impl& impl, const table::TableKey& key,
                                  bool inspect,
                                  const std::function<void(std::uint32_t, std::uint32_t)>& on_band);

}  // namespace caustics::net

// SPDX-License-Identifier: Apache-2.0
// Mapping of domain errors to gRPC status codes, the exception guard every handler runs
// in (a throw would otherwise become UNKNOWN), and the shared-secret token check.
#pragma once

#include <exception>
#include <string>
#include <string_view>

#include <grpcpp/server_context.h>
#include <grpcpp/support/status.h>

#include "common/util/result.h"
#include "common/util/log.h"

namespace caustics::service {

// Returns the status of `error`: invalid_argument -> INVALID_ARGUMENT, not_found ->
// NOT_FOUND, io_error and internal -> INTERNAL; the message is kept.
grpc::Status to_status(const Error& error);

// Returns OK when `token` is empty or the call carries "authorization: Bearer <token>",
// else UNAUTHENTICATED.
grpc::Status check_token(const grpc::ServerContext& context, const std::string& token);

// Returns body(), or INTERNAL naming `rpc` when it throws (logged). Never throws.
template <typename Body>
grpc::Status guarded(std::string_view rpc, Body&& body) noexcept {
    try {
        return body();
    } catch (const std::exception& e) {
        try {
            log::error(std::string(rpc) + ": internal error: " + e.what());
        } catch (...) {
        }
        return grpc::Status(grpc::StatusCode::INTERNAL, "internal error");
    } catch (...) {
        return grpc::Status(grpc::StatusCode::INTERNAL, "internal error");
    }
}

}  // namespace caustics::service

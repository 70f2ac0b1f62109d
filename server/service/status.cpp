// SPDX-License-Identifier: Apache-2.0
#include "server/service/status.h"

namespace caustics::service {

grpc::Status to_status(const Error& error) {
    switch (error.code) {
    case ErrorCode::invalid_argument:
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, error.message);
    case ErrorCode::not_found:
        return grpc::Status(grpc::StatusCode::NOT_FOUND, error.message);
    case ErrorCode::io_error:
    case ErrorCode::internal:
        break;
    }
    return grpc::Status(grpc::StatusCode::INTERNAL, error.message);
}

grpc::Status check_token(const grpc::ServerContext& context, const std::string& token) {
    if (token.empty())
        return grpc::Status::OK;
    const std::string expected = "Bearer " + token;
    const auto& metadata = context.client_metadata();
    const auto it = metadata.find("authorization");
    if (it != metadata.end()) {
        const std::string_view got(it->second.data(), it->second.size());
        // Constant-time comparison (no early exit on the first differing byte).
        unsigned diff = got.size() == expected.size() ? 0u : 1u;
        for (std::size_t k = 0; k < expected.size(); ++k)
            diff |= static_cast<unsigned>(expected[k] ^ (k < got.size() ? got[k] : 0));
        if (diff == 0)
            return grpc::Status::OK;
    }
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                        "missing or wrong token (metadata \"authorization: Bearer ...\")");
}

}  // namespace caustics::service

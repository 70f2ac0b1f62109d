// SPDX-License-Identifier: Apache-2.0
#include "client/net/proto_convert.h"

namespace caustics::net {

RemoteTableState state_from_proto(v1::TableState state) {
    switch (state) {
    case v1::TABLE_STATE_PENDING: return RemoteTableState::pending;
    case v1::TABLE_STATE_COMPLETE: return RemoteTableState::complete;
    case v1::TABLE_STATE_FAILED: return RemoteTableState::failed;
    default: return RemoteTableState::absent;
    }
}

ServerStats server_stats_from_proto(const v1::GetStatsResponse& reply) {
    ServerStats s;
    s.hits = reply.hits();
    s.misses = reply.misses();
    s.computed = reply.computed();
    s.bytes_served = reply.bytes_served();
    s.corrupt_entries = reply.corrupt_entries();
    s.tables = reply.tables();
    s.meshes = reply.meshes();
    s.table_bytes = reply.table_bytes();
    return s;
}

std::string status_code_name(grpc::StatusCode code) {
    switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "status " + std::to_string(static_cast<int>(code));
    }
}

}  // namespace caustics::net

// SPDX-License-Identifier: Apache-2.0
// Domain <-> caustics.v1 message conversions of the worker (internal to client/net: only
// .cpp files include it, so that the generated headers stay out of public headers).
#pragma once

#include <optional>
#include <string>

#include <grpcpp/support/status.h>

#include "caustics/v1/cache_service.pb.h"
#include "client/net/cache_client.h"
#include "client/net/table_spec.h"
#include "common/scene/mesh_hash.h"
#include "common/table/table.h"

namespace caustics::net {

// Returns the 16 key bytes as a protobuf `bytes` value.
std::string key_bytes(const table::TableKey& key);
// Returns the key of a 16-byte `bytes` value, or nullopt for any other length.
std::optional<table::TableKey> key_from_bytes(const std::string& bytes);

// Returns the 16 hash bytes as a protobuf `bytes` value.
std::string hash_bytes(const scene::MeshHash& hash);
// Returns the hash of a 16-byte `bytes` value, or nullopt for any other length.
std::optional<scene::MeshHash> hash_from_bytes(const std::string& bytes);

// Returns the state of a caustics.v1.TableState (UNSPECIFIED and unknown values: absent).
RemoteTableState state_from_proto(v1::TableState state);

// Returns the persistent counters of a GetStats answer (hits ... table_bytes).
ServerStats server_stats_from_proto(const v1::GetStatsResponse& reply);

// Fills `out` with the PrecomputeSpec of `request` (every field; never fails).
void to_proto(const TableRequest& request, v1::PrecomputeSpec* out);

// Returns the name of a gRPC status code, e.g. "UNAVAILABLE".
std::string status_code_name(grpc::StatusCode code);

}  // namespace caustics::net
